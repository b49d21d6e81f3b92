# sagitta_add_library(<name> SOURCES ... DEPS ...)
#   One library per folder. Target name sagitta_<name>; include root is the repository top,
#   so code includes "core/csv.h", "kinematics/butterworth.h", ...
function(sagitta_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(sagitta_${name} STATIC ${ARG_SOURCES})
  target_include_directories(sagitta_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sagitta_${name} PUBLIC ${ARG_DEPS})
  target_compile_definitions(sagitta_${name} PRIVATE SAGITTA_VERSION="${PROJECT_VERSION}")
endfunction()

# sagitta_add_test(<module> <name> SOURCES ... DEPS ... [FIXTURES fixture...])
#   A GoogleTest executable <module>_<name>; its tests are registered with CTest as
#   <module>/<Suite>.<Test>. SAGITTA_TESTDATA_DIR (checked-in data), SAGITTA_BINARY_DIR and
#   SAGITTA_EXE (the sagitta executable) are compiled in. FIXTURES names the CTest fixture the tests
#   require (one per executable), e.g. synth_default (the sample clip rendered at test time, see testdata/CMakeLists.txt).
function(sagitta_add_test module name)
  if(NOT SAGITTA_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;FIXTURES" ${ARGN})
  set(target ${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    SAGITTA_TESTDATA_DIR="${SAGITTA_TESTDATA_DIR}"
    SAGITTA_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SAGITTA_EXE="${PROJECT_BINARY_DIR}/bin/sagitta")
  set(props "")
  list(LENGTH ARG_FIXTURES n_fixtures)
  if(n_fixtures GREATER 1)
    # gtest_discover_tests passes PROPERTIES through as a flat list, so a second fixture name
    # would be read as a property name: refuse instead of silently not running that fixture.
    message(FATAL_ERROR "sagitta_add_test(${module} ${name}): one fixture per test executable")
  endif()
  if(ARG_FIXTURES)
    set(props PROPERTIES FIXTURES_REQUIRED "${ARG_FIXTURES}")
  endif()
  gtest_discover_tests(${target} TEST_PREFIX "${module}/" DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR} ${props})
endfunction()
