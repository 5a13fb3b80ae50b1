cmake_minimum_required(VERSION 3.20)
project(saferoute VERSION 0.1.0 LANGUAGES CXX)

# Release unless the caller asks otherwise: the tools are numerical and are timed.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Off for a user's or a packager's build (make install, a plain cmake): a newer or older
# compiler's new warning must not stop an install; on where the project's own developers
# build (make, make test, CI).
option(SAFEROUTE_WERROR "Treat compiler warnings as errors" OFF)
option(SAFEROUTE_BENCHMARKS "Build the Google Benchmark kernels" ON)
# Off by default, so that an installed binary runs on any x86-64; the Makefile's own
# build (make, make test, make bench) turns it on.
option(SAFEROUTE_NATIVE "Use the build machine's vector instructions (-march=native)" OFF)
option(SAFEROUTE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAFEROUTE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
# The C++ runtime linked into the tools that use no shared C++ library: loading the shared
# one took 1.2 of eda-preprocess's 25 ms on a 150 s recording (off for the sanitizers).
option(SAFEROUTE_STATIC_CXX_RUNTIME "Link libstdc++ and libgcc statically into the tools" ON)
if(SAFEROUTE_SANITIZE OR SAFEROUTE_FUZZ)
  set(SAFEROUTE_STATIC_CXX_RUNTIME OFF)
endif()

# make sanitize and make fuzz: every report is fatal (-fno-sanitize-recover), so a test that
# triggers one fails.
if(SAFEROUTE_SANITIZE OR SAFEROUTE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SAFEROUTE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The weighted Gram matrix of an EM fit is 2.5x faster with the build machine's vector
# instructions. It applies to every target: Eigen's memory alignment must agree across all
# translation units. Off for binaries that must run on other processors (make install).
if(SAFEROUTE_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's own avx512fintrin.h trips -Wmaybe-uninitialized wherever Eigen's AVX-512 code
  # is inlined (GCC bug 105593, fixed in GCC 13): a false positive we cannot fix at its source.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
# No implicit fused multiply-adds: the simulator writes the same bytes on every processor.
add_compile_options(-ffp-contract=off)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_library(LIBDEFLATE_LIBRARY deflate REQUIRED)
# libbiosig (Debian's libbiosig-dev) reads EDF, BDF, GDF and AcqKnowledge recordings. It is
# opened by its SONAME when a tool first reads such a file (lib/eda/recording.cpp): linked,
# it and its dependencies (DCMTK, ICU, libxml2) cost every run 3 ms of dynamic linking.
find_library(BIOSIG_LIBRARY biosig REQUIRED)
find_path(BIOSIG_INCLUDE_DIR biosig.h REQUIRED)
execute_process(COMMAND ${CMAKE_OBJDUMP} -p ${BIOSIG_LIBRARY} OUTPUT_VARIABLE BIOSIG_DYNAMIC
                RESULT_VARIABLE BIOSIG_OBJDUMP_RESULT)
string(REGEX MATCH "SONAME +([^ \n]+)" BIOSIG_SONAME_LINE "${BIOSIG_DYNAMIC}")
set(BIOSIG_SONAME "${CMAKE_MATCH_1}")
if(NOT BIOSIG_SONAME)
  message(FATAL_ERROR "no SONAME found in ${BIOSIG_LIBRARY} (objdump -p)")
endif()
# libxdf (Debian's libxdf-dev) reads Lab Streaming Layer recordings, from a plugin of ours
# (lib/formats/xdf_plugin.cpp) that read_xdf opens when it reads one: libxdf and pugixml are
# C++ libraries on the shared C++ runtime, which the tools can then do without.
find_library(XDF_LIBRARY xdf REQUIRED)
find_path(XDF_INCLUDE_DIR xdf.h REQUIRED)

# Every dependency is a Debian package (scripts/install-deps installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
# Boost.Math (headers only): the chi-square distribution of the likelihood-ratio test.
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt>=3.11)

# GCC 12 false positives on idiomatic code, fixed in GCC 13: -Wrestrict on std::string
# concatenation at -O2 and above (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# Warnings for project code only (imported targets are system headers).
add_library(saferoute_warnings INTERFACE)
target_compile_options(saferoute_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                    -Wconversion -Wno-sign-conversion)
if(SAFEROUTE_WERROR)
  target_compile_options(saferoute_warnings INTERFACE -Werror)
endif()

# BUILD_TESTING (CTest's option, on by default): the tests, and Catch2 with them.
include(CTest)
include(GNUInstallDirs)
# Plugins (the XDF reader): installed under LIBDIR/saferoute and found from the executable's
# own directory; this build tree has them at the same place relative to its bin.
set(SAFEROUTE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/saferoute)
file(RELATIVE_PATH SAFEROUTE_PLUGIN_RELATIVE_DIR ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SAFEROUTE_PLUGIN_INSTALL_DIR})
set(SAFEROUTE_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/${SAFEROUTE_PLUGIN_INSTALL_DIR})
add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(docs/man)
if(BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
  add_subdirectory(tests)
endif()
if(SAFEROUTE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SAFEROUTE_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The schemas of every document the tools read and write.
install(DIRECTORY schemas/ DESTINATION ${CMAKE_INSTALL_DATADIR}/saferoute/schemas)
