# Modules, bottom first; dependencies point down only (docs/architecture.md).
add_subdirectory(io)
add_subdirectory(random)
add_subdirectory(signal)
add_subdirectory(features)
add_subdirectory(experiment)
add_subdirectory(sim)
add_subdirectory(model)
add_subdirectory(cli)
