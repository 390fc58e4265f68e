# Tests: one GoogleTest binary per component under unit/, multi-process tests under integration/,
# Google Benchmark programs under bench/, libFuzzer targets under fuzz/.
include(GoogleTest)

# Where tests find the published CLGSCE files (read, never copied) and the project's test data.
set(UAVFARM_CLGSCE_DIR "${PROJECT_SOURCE_DIR}/../shared/clgsce" CACHE PATH
    "A CLGSCE-layout directory (task_sets/, ground_truth/, system_prompts/, ...)")

# uavfarm_test(NAME SOURCES ... LIBS ...): a GoogleTest binary registered with CTest.
function(uavfarm_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  uavfarm_target(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    UAVFARM_CLGSCE_DIR="${UAVFARM_CLGSCE_DIR}"
    UAVFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UAVFARM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# uavfarm_bench(NAME SOURCES ... LIBS ...): a Google Benchmark program (not run by ctest).
function(uavfarm_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  uavfarm_target(${name})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    UAVFARM_CLGSCE_DIR="${UAVFARM_CLGSCE_DIR}"
    UAVFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# uavfarm_fuzz(NAME SOURCES ... INSTRUMENT <library> [LIBS ...]): a libFuzzer program over an
# instrumented copy of INSTRUMENT (its sources compiled again with coverage and ASan/UBSan, so
# the fuzzer sees its code; the library's own dependencies are linked as they are). Needs
# UAVFARM_FUZZ=ON and clang; otherwise does nothing (with a warning for a non-clang compiler).
function(uavfarm_fuzz name)
  cmake_parse_arguments(F "" "INSTRUMENT" "SOURCES;LIBS" ${ARGN})
  if(NOT UAVFARM_FUZZ)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "UAVFARM_FUZZ needs clang; ${name} is not built")
    return()
  endif()
  get_target_property(sources ${F_INSTRUMENT} SOURCES)
  get_target_property(dir ${F_INSTRUMENT} SOURCE_DIR)
  get_target_property(libs ${F_INSTRUMENT} LINK_LIBRARIES)
  list(TRANSFORM sources PREPEND "${dir}/")
  set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_library(${F_INSTRUMENT}_fuzzing STATIC ${sources})
  uavfarm_target(${F_INSTRUMENT}_fuzzing)
  target_compile_options(${F_INSTRUMENT}_fuzzing PRIVATE -fsanitize=fuzzer-no-link ${sanitizers})
  target_link_libraries(${F_INSTRUMENT}_fuzzing PUBLIC ${libs})
  add_executable(${name} ${F_SOURCES})
  uavfarm_target(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${sanitizers})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${F_INSTRUMENT}_fuzzing ${F_LIBS})
endfunction()

file(GLOB UAVFARM_TEST_DIRS LIST_DIRECTORIES true
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/integration/*
     ${CMAKE_CURRENT_SOURCE_DIR}/bench/* ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*)
# UAVFARM_TEST_COMPONENTS="datasets;coordinator" builds only those components' test folders
# (quicker iteration on one component); empty builds all.
set(UAVFARM_TEST_COMPONENTS "" CACHE STRING "Test folders to build (empty = all)")
foreach(dir ${UAVFARM_TEST_DIRS})
  get_filename_component(component ${dir} NAME)
  if(UAVFARM_TEST_COMPONENTS AND NOT component IN_LIST UAVFARM_TEST_COMPONENTS)
    continue()
  endif()
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Layering (scripts/check-layers): no include of production code crosses a layer upward, and
# each file includes only headers of the targets it links. The targets, their file sets and
# links are written here for the check, once every target of the project exists.
function(uavfarm_collect_targets dir out)
  get_directory_property(targets DIRECTORY ${dir} BUILDSYSTEM_TARGETS)
  get_directory_property(subdirs DIRECTORY ${dir} SUBDIRECTORIES)
  foreach(sub ${subdirs})
    if(NOT sub MATCHES "^${PROJECT_SOURCE_DIR}/tests(/|$)")
      uavfarm_collect_targets(${sub} sub_targets)
      list(APPEND targets ${sub_targets})
    endif()
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
function(uavfarm_json_list out)
  set(items "")
  foreach(item ${ARGN})
    # $<LINK_ONLY:x> marks a private link of a static library: not part of its interface.
    if(NOT item MATCHES "[$<>\"]")
      list(APPEND items "\"${item}\"")
    endif()
  endforeach()
  list(JOIN items ", " joined)
  set(${out} "[${joined}]" PARENT_SCOPE)
endfunction()
uavfarm_collect_targets(${PROJECT_SOURCE_DIR} UAVFARM_ALL_TARGETS)
set(UAVFARM_TARGETS_JSON "")
foreach(t ${UAVFARM_ALL_TARGETS})
  get_target_property(type ${t} TYPE)
  if(type STREQUAL "UTILITY")
    continue()
  endif()
  get_target_property(dir ${t} SOURCE_DIR)
  set(sources "")
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(raw ${t} SOURCES)
    foreach(s ${raw})
      get_filename_component(s ${s} ABSOLUTE BASE_DIR ${dir})
      list(APPEND sources ${s})
    endforeach()
  endif()
  set(public "")
  set(private "")
  get_target_property(sets ${t} HEADER_SETS)
  get_target_property(interface_sets ${t} INTERFACE_HEADER_SETS)
  foreach(set_name ${sets} ${interface_sets})
    if(set_name)
      get_target_property(files ${t} HEADER_SET_${set_name})
      foreach(f ${files})
        get_filename_component(f ${f} ABSOLUTE BASE_DIR ${dir})
        if(set_name IN_LIST interface_sets)
          list(APPEND public ${f})
        else()
          list(APPEND private ${f})
        endif()
      endforeach()
    endif()
  endforeach()
  get_target_property(links ${t} LINK_LIBRARIES)
  get_target_property(interface_links ${t} INTERFACE_LINK_LIBRARIES)
  foreach(v links interface_links)
    if(NOT ${v})
      set(${v} "")
    endif()
  endforeach()
  uavfarm_json_list(sources_json ${sources})
  uavfarm_json_list(public_json ${public})
  uavfarm_json_list(private_json ${private})
  uavfarm_json_list(links_json ${links})
  uavfarm_json_list(interface_links_json ${interface_links})
  string(APPEND UAVFARM_TARGETS_JSON
    "  {\"name\": \"${t}\", \"sources\": ${sources_json}, \"public_headers\": ${public_json},"
    " \"private_headers\": ${private_json}, \"links\": ${links_json},"
    " \"interface_links\": ${interface_links_json}},\n")
endforeach()
string(REGEX REPLACE ",\n$" "\n" UAVFARM_TARGETS_JSON "${UAVFARM_TARGETS_JSON}")
file(WRITE ${CMAKE_BINARY_DIR}/uavfarm_targets.json.tmp
     "{\"binary_dir\": \"${CMAKE_BINARY_DIR}\", \"targets\": [\n${UAVFARM_TARGETS_JSON}]}\n")
configure_file(${CMAKE_BINARY_DIR}/uavfarm_targets.json.tmp ${CMAKE_BINARY_DIR}/uavfarm_targets.json
               COPYONLY)
set(UAVFARM_CHECK_LAYERS ${PROJECT_SOURCE_DIR}/scripts/check-layers)
add_test(NAME layering COMMAND ${UAVFARM_CHECK_LAYERS} --root ${PROJECT_SOURCE_DIR}
         --manifest ${CMAKE_BINARY_DIR}/uavfarm_targets.json
         --doc ${PROJECT_SOURCE_DIR}/docs/architecture.md)
# The check itself: a fixture tree with upward includes fails, naming each one; a clean one passes.
set(UAVFARM_LAYERING_FIXTURES ${CMAKE_CURRENT_SOURCE_DIR}/layering)
add_test(NAME layering_fixture_upward_fails
         COMMAND ${UAVFARM_CHECK_LAYERS} --root ${UAVFARM_LAYERING_FIXTURES}/upward)
set_tests_properties(layering_fixture_upward_fails PROPERTIES WILL_FAIL TRUE)
add_test(NAME layering_fixture_upward_names_violations
         COMMAND ${UAVFARM_CHECK_LAYERS} --root ${UAVFARM_LAYERING_FIXTURES}/upward)
set_tests_properties(layering_fixture_upward_names_violations PROPERTIES PASS_REGULAR_EXPRESSION
  "scoring/table.h:3: includes sim_worker/episode/closed_loop.h \\(layer sim_worker/episode above layer scoring\\)\nsim_worker/observe/render.cc:3: includes sim_worker/script/value.h \\(layer sim_worker/script above layer sim_worker/observe\\)\nsim_worker/radar/radar.cc: folder sim_worker/radar has no layer")
add_test(NAME layering_fixture_clean_passes
         COMMAND ${UAVFARM_CHECK_LAYERS} --root ${UAVFARM_LAYERING_FIXTURES}/clean)
# The clean tree again, with targets where the episode loop does not link base, whose header it
# includes.
add_test(NAME layering_fixture_unlinked_header_fails
         COMMAND ${UAVFARM_CHECK_LAYERS} --root ${UAVFARM_LAYERING_FIXTURES}/clean
                 --manifest ${UAVFARM_LAYERING_FIXTURES}/clean_unlinked_targets.json)
set_tests_properties(layering_fixture_unlinked_header_fails PROPERTIES PASS_REGULAR_EXPRESSION
  "sim_worker/episode/loop.cc:2: includes base/utf8.h \\(target fixture_episode does not link fixture_base\\)")
