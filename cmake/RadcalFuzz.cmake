# Fuzz targets.
#
# Every parser has a libFuzzer entry point `LLVMFuzzerTestOneInput` in tests/fuzz/<name>_fuzz.cpp.
#   - With RADCAL_FUZZ=ON (the `fuzz` preset, clang) it links with -fsanitize=fuzzer and is a real
#     coverage-guided fuzzer; scripts/fuzz.sh runs every target for a while on its seeds.
#   - Otherwise (gcc, the release and asan presets) it links with fuzz_replay_main.cpp and ctest runs
#     it once over its seed inputs, so the seeds stay a regression test under the sanitizers.
#
# radcal_add_fuzzer(<name> SOURCES <files...> LIBS <targets...> SEEDS <files...>
#                   [SEEDS_FROM_TEST_DATA] [SEEDS_FIXTURE <fixture>])
#   SEEDS_FROM_TEST_DATA  the seeds are real captures (RADCAL_TEST_DATA) or made from them: without
#                         the test data no seed run is added and scripts/fuzz.sh starts from an
#                         empty corpus.
#   SEEDS_FIXTURE         the seeds are written at test time by the ctest fixture of that name
#                         (radcal_add_fuzz_seeds); the seed run requires it.
#
# radcal_add_fuzz_seeds(<fixture> GENERATOR <target> ARGS <args...>)
#   Seeds made from the real captures are written when the tests run, never at build time (the
#   build must not need the captures): <target> runs with <args> as the ctest fixture setup
#   <fixture>, labelled `fuzz_seeds` (scripts/fuzz.sh runs `ctest -L fuzz_seeds` before fuzzing).
#   Added only when the test data is there.
option(RADCAL_FUZZ "Build libFuzzer targets (requires clang)" OFF)

add_custom_target(fuzzers)

function(radcal_add_fuzzer name)
  cmake_parse_arguments(ARG "SEEDS_FROM_TEST_DATA" "SEEDS_FIXTURE" "SOURCES;LIBS;SEEDS" ${ARGN})
  set(target ${name}_fuzz)
  set(seeds ${ARG_SEEDS})
  if(ARG_SEEDS_FROM_TEST_DATA AND NOT RADCAL_TEST_DATA_FOUND)
    set(seeds "")
  endif()
  if(RADCAL_FUZZ)
    add_executable(${target} ${ARG_SOURCES})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_replay_main.cpp)
    if(seeds)
      add_test(NAME ${target}_seeds COMMAND ${target} ${seeds})
      if(ARG_SEEDS_FIXTURE)
        set_tests_properties(${target}_seeds PROPERTIES FIXTURES_REQUIRED ${ARG_SEEDS_FIXTURE})
      endif()
    endif()
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} radcal_compile_options)
  add_dependencies(fuzzers ${target})
  # scripts/fuzz.sh reads the seed list from here.
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz/${name}.seeds "${seeds}")
endfunction()

function(radcal_add_fuzz_seeds fixture)
  cmake_parse_arguments(ARG "" "GENERATOR" "ARGS" ${ARGN})
  if(NOT RADCAL_TEST_DATA_FOUND)
    return()
  endif()
  add_test(NAME ${fixture} COMMAND ${ARG_GENERATOR} ${ARG_ARGS})
  set_tests_properties(${fixture} PROPERTIES FIXTURES_SETUP ${fixture} LABELS fuzz_seeds)
  add_dependencies(fuzzers ${ARG_GENERATOR})
endfunction()

# Coverage instrumentation for all radcal code, so the fuzzers see inside the parsers.
if(RADCAL_FUZZ)
  target_compile_options(radcal_compile_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
