# Helpers that give every coopnav target the same compiler settings.
# Third-party headers are included as SYSTEM so that -Werror applies to our code only.

set(COOPNAV_WARNINGS -Wall -Wextra -Wpedantic)
if(COOPNAV_WERROR)
  list(APPEND COOPNAV_WARNINGS -Werror)
endif()

# The fuzz build (scripts/fuzz, build-fuzz): every target instrumented for libFuzzer's coverage
# and for ASan/UBSan; the harnesses add -fsanitize=fuzzer at their link (fuzz/CMakeLists.txt).
if(COOPNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COOPNAV_FUZZ=ON needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(COOPNAV_SANITIZE)
  add_compile_options(-fsanitize=${COOPNAV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${COOPNAV_SANITIZE})
endif()

# coopnav_library(NAME <domain> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Builds coopnav_<domain> as a shared library with alias coopnav::<domain>;
# its public headers live in <domain>/include/coopnav/<domain>/.
function(coopnav_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(target coopnav_${ARG_NAME})
  add_library(${target} SHARED ${ARG_SOURCES})
  add_library(coopnav::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target}
    PUBLIC  ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${COOPNAV_WARNINGS})
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  coopnav_install_library(${target})
endfunction()

# Installs a shared library beside the others, finding its siblings through $ORIGIN.
function(coopnav_install_library target)
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN")
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# coopnav_test(NAME <name> SOURCES ... LIBS ... LABEL unit|integration|multiprocess|realdata
#              [TIMEOUT seconds] [SANITIZER_ENVIRONMENT VAR=value ...])
# One GoogleTest binary; every test case becomes its own ctest entry with the label.
# Sanitizer builds (unoptimised, instrumented) get five times the time-out, and
# SANITIZER_ENVIRONMENT is set for their runs only.
function(coopnav_test)
  cmake_parse_arguments(ARG "" "NAME;LABEL;TIMEOUT" "SOURCES;LIBS;SANITIZER_ENVIRONMENT" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(extra_properties)
  if(COOPNAV_SANITIZE)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 5")
    if(ARG_SANITIZER_ENVIRONMENT)
      set(extra_properties ENVIRONMENT "${ARG_SANITIZER_ENVIRONMENT}")
    endif()
  endif()
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_options(${ARG_NAME} PRIVATE ${COOPNAV_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} coopnav::test_support GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${ARG_NAME}
    TEST_PREFIX "${ARG_NAME}."
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} ${extra_properties}
    DISCOVERY_TIMEOUT 60)
endfunction()

# coopnav_benchmark(NAME <name> SOURCES ... LIBS ...)
function(coopnav_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  target_compile_options(${ARG_NAME} PRIVATE ${COOPNAV_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()
