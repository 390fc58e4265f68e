cmake_minimum_required(VERSION 3.22)
project(uavfarm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Off for a user's build (the binaries only); scripts/test and the debug, asan and fuzz presets
# turn it on.
option(UAVFARM_BUILD_TESTS "Build tests and benchmarks" OFF)
option(UAVFARM_FUZZ "Build libFuzzer targets (needs clang)" OFF)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0)

# Bullet in double precision: the simulator's determinism and settle tolerances are stated in
# doubles, and Debian ships the float64 build beside the float one.
# Looked for under the multiarch directory of whatever machine this is (x86_64-linux-gnu,
# aarch64-linux-gnu, ...), not a fixed one.
find_file(UAVFARM_BULLET64_CONFIG BulletConfig-float64.cmake
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/bullet /usr/lib/cmake/bullet
                /usr/local/lib/cmake/bullet
          NO_DEFAULT_PATH)
if(NOT UAVFARM_BULLET64_CONFIG)
  message(FATAL_ERROR "Bullet's float64 build (BulletConfig-float64.cmake, Debian's libbullet-dev) "
                      "not found under /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/bullet; "
                      "run scripts/setup-deps")
endif()
include(${UAVFARM_BULLET64_CONFIG})
add_library(uavfarm_bullet INTERFACE)
target_include_directories(uavfarm_bullet SYSTEM INTERFACE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(uavfarm_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(uavfarm_bullet INTERFACE
  BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)

# The project's own code compiles without warnings. CI (scripts/test) makes them errors; a
# plain build does not, so a newer compiler's new warnings do not stop a user's build.
option(UAVFARM_WERROR "Treat the project's compiler warnings as errors (on in CI)" OFF)
set(UAVFARM_WARNINGS -Wall -Wextra)
if(UAVFARM_WERROR)
  list(APPEND UAVFARM_WARNINGS -Werror)
endif()
function(uavfarm_target name)
  target_compile_options(${name} PRIVATE ${UAVFARM_WARNINGS})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

add_subdirectory(base)
add_subdirectory(protos)
add_subdirectory(scoring)
add_subdirectory(datasets)
add_subdirectory(sim_worker)
add_subdirectory(llm_gateway)
add_subdirectory(coordinator)

# `cmake --install` and `cpack -G DEB`: the binaries, the project's own suites, prompt packs,
# example specs and gateway configs, and the docs (docs/deploy.md, "Installing"). The published
# CLGSCE files are not the project's and are never installed; specs name them by --clgsce DIR.
include(GNUInstallDirs)
foreach(binary uavfarm uavfarm-coordinator uavfarm-gateway uavfarm-worker uavfarm-health-probe
               uavfarm-generate-suites)
  if(TARGET ${binary})
    install(TARGETS ${binary} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
set(UAVFARM_DATA_DIR ${CMAKE_INSTALL_DATADIR}/uavfarm)
install(DIRECTORY datasets/suites/ DESTINATION ${UAVFARM_DATA_DIR}/suites)
install(DIRECTORY datasets/prompts/ DESTINATION ${UAVFARM_DATA_DIR}/prompts)
install(DIRECTORY specs/ DESTINATION ${UAVFARM_DATA_DIR}/specs)
install(FILES deploy/local/gateway-synthetic.textproto DESTINATION ${UAVFARM_DATA_DIR}/configs)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_PACKAGE_NAME uavfarm)
set(CPACK_PACKAGE_VENDOR "uavfarm")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Evaluation farm for closed-loop LLM-driven UAV operation code generation")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "uavfarm developers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The runtime libraries' packages, from the binaries themselves (dpkg-shlibdeps).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)

if(UAVFARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
