# Fuzz targets.
#
# Every parser has a libFuzzer entry point `LLVMFuzzerTestOneInput` in tests/fuzz/<name>_fuzz.cpp.
#   - With RADCAL_FUZZ=ON (the `fuzz` preset, clang) it links with -fsanitize=fuzzer and is a real
#     coverage-guided fuzzer; scripts/fuzz.sh runs every target for a while on seeds made from the
#     real captures.
#   - Otherwise (gcc, the release and asan presets) it links with fuzz_replay_main.cpp and ctest runs
#     it once over its seed inputs, so the seeds stay a regression test under the sanitizers.
#
# radcal_add_fuzzer(<name> SOURCES <files...> LIBS <targets...> SEEDS <files...>)
option(RADCAL_FUZZ "Build libFuzzer targets (requires clang)" OFF)

add_custom_target(fuzzers)

function(radcal_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;SEEDS" ${ARGN})
  set(target ${name}_fuzz)
  if(RADCAL_FUZZ)
    add_executable(${target} ${ARG_SOURCES})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_replay_main.cpp)
    add_test(NAME ${target}_seeds COMMAND ${target} ${ARG_SEEDS})
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} radcal_compile_options)
  add_dependencies(fuzzers ${target})
  # scripts/fuzz.sh reads the seed list from here.
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz/${name}.seeds "${ARG_SEEDS}")
endfunction()

# Coverage instrumentation for all radcal code, so the fuzzers see inside the parsers.
if(RADCAL_FUZZ)
  target_compile_options(radcal_compile_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
