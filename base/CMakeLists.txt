# base: what every component shares, depending on nothing of ours.
add_library(uavfarm_base utf8.cc file.cc csv.cc secret.cc angles.cc hash.cc random.cc)
uavfarm_target(uavfarm_base)
target_sources(uavfarm_base
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    angles.h csv.h file.h hash.h random.h secret.h utf8.h)
target_link_libraries(uavfarm_base PUBLIC absl::status absl::statusor absl::strings)

# The log every binary writes through (log.h), with its --log_format and --log_level flags.
add_library(uavfarm_base_log log.cc)
uavfarm_target(uavfarm_base_log)
target_sources(uavfarm_base_log
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    log.h)
target_link_libraries(uavfarm_base_log PUBLIC absl::flags absl::strings absl::synchronization
  absl::time PRIVATE nlohmann_json::nlohmann_json)

# The UTF-8 rules applied to every string field of a protobuf message.
add_library(uavfarm_base_proto proto_utf8.cc textproto.cc)
uavfarm_target(uavfarm_base_proto)
target_sources(uavfarm_base_proto
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    proto_utf8.h textproto.h)
target_link_libraries(uavfarm_base_proto PUBLIC uavfarm_base protobuf::libprotobuf absl::strings)

# --version of every binary: the project version, `git describe` at configure time, build type.
find_package(Git QUIET)
set(UAVFARM_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE UAVFARM_GIT_DESCRIBE
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT UAVFARM_GIT_DESCRIBE)
    set(UAVFARM_GIT_DESCRIBE "unknown")
  endif()
endif()
set(UAVFARM_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
if(NOT UAVFARM_BUILD_TYPE)
  set(UAVFARM_BUILD_TYPE "no build type")
endif()
configure_file(version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
add_library(uavfarm_version ${CMAKE_CURRENT_BINARY_DIR}/version.cc)
uavfarm_target(uavfarm_version)
target_sources(uavfarm_version
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    version.h)
target_link_libraries(uavfarm_version PUBLIC absl::flags_config)

# uavfarm_embed_files(OUT <file.cc> DIR <dir> PATTERNS <glob>... HEADER <include> NAMESPACE <ns>
#                     FUNCTION <name> TYPE <struct> COMMENT <text>): generates OUT from the files
# of DIR matching PATTERNS at build time (embed_files.cmake says what it holds); add OUT to a
# target's sources.
set(UAVFARM_EMBED_FILES_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
    CACHE INTERNAL "The script behind uavfarm_embed_files")
function(uavfarm_embed_files)
  cmake_parse_arguments(E "" "OUT;DIR;HEADER;NAMESPACE;FUNCTION;TYPE;COMMENT" "PATTERNS" ${ARGN})
  set(inputs "")
  foreach(p ${E_PATTERNS})
    file(GLOB matched CONFIGURE_DEPENDS ${E_DIR}/${p})
    list(APPEND inputs ${matched})
  endforeach()
  string(REPLACE ";" "|" patterns "${E_PATTERNS}")  # A list would split the argument.
  add_custom_command(
    OUTPUT ${E_OUT}
    COMMAND ${CMAKE_COMMAND} -DDIR=${E_DIR} "-DPATTERNS=${patterns}" -DOUT=${E_OUT}
            -DHEADER=${E_HEADER} -DNAMESPACE=${E_NAMESPACE} -DFUNCTION=${E_FUNCTION}
            -DTYPE=${E_TYPE} -P ${UAVFARM_EMBED_FILES_SCRIPT}
    DEPENDS ${inputs} ${UAVFARM_EMBED_FILES_SCRIPT}
    COMMENT "${E_COMMENT}"
    VERBATIM)
endfunction()

# RPC plumbing (gRPC): a target of its own, so what links only the pure base stays free of gRPC.
add_subdirectory(rpc)
