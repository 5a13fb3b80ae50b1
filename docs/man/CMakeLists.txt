# Man pages (help2man, from each tool's --help and the sections in docs/man/*.h2m) and bash
# completions (scripts/make-completion, from the same --help), built with the tools and
# installed with them. Without help2man there are no man pages (scripts/install-deps
# installs it).
get_property(tools GLOBAL PROPERTY SAFEROUTE_TOOLS)
find_program(HELP2MAN help2man)
if(NOT HELP2MAN)
  message(STATUS "help2man not found: no man pages")
endif()
set(pages "")
set(completions "")
foreach(tool ${tools})
  set(completion ${PROJECT_BINARY_DIR}/share/bash-completion/completions/${tool})
  add_custom_command(OUTPUT ${completion}
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/make-completion $<TARGET_FILE:${tool}> ${completion}
    DEPENDS ${tool} ${PROJECT_SOURCE_DIR}/scripts/make-completion VERBATIM)
  list(APPEND completions ${completion})
  install(FILES ${completion} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
  if(HELP2MAN)
    set(page ${PROJECT_BINARY_DIR}/share/man/man1/${tool}.1)
    add_custom_command(OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/man/man1
      COMMAND ${HELP2MAN} --no-info --no-discard-stderr --version-string=${PROJECT_VERSION}
              --include=${CMAKE_CURRENT_SOURCE_DIR}/${tool}.h2m
              --include=${CMAKE_CURRENT_SOURCE_DIR}/common.h2m
              --output=${page} $<TARGET_FILE:${tool}>
      DEPENDS ${tool} ${CMAKE_CURRENT_SOURCE_DIR}/${tool}.h2m ${CMAKE_CURRENT_SOURCE_DIR}/common.h2m
      VERBATIM)
    list(APPEND pages ${page})
    install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  endif()
endforeach()
add_custom_target(saferoute_docs ALL DEPENDS ${pages} ${completions})
