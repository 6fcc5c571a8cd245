# libFuzzer harnesses (fuzz/README.md). With FORMSIM_BUILD_FUZZERS (clang only, preset `fuzz`): one
# fuzz_<name> executable each, linked with -fsanitize=fuzzer. With FORMSIM_BUILD_TESTS: a replay
# executable each (no libFuzzer) that feeds the committed corpus and every recorded crasher to the
# harness, registered in CTest as fuzz_replay.<name> with label `fuzz`.

# formsim_add_fuzzer(NAME DEPS ...): harness fuzz_<NAME>.cpp, seeds corpus/<NAME>, crashers regressions/<NAME>.
function(formsim_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  set(defs FORMSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(FORMSIM_BUILD_FUZZERS)
    add_executable(fuzz_${name} ${src})
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS} spdlog::spdlog formsim_options)
    target_compile_definitions(fuzz_${name} PRIVATE ${defs})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(FORMSIM_BUILD_TESTS)
    add_executable(fuzz_replay_${name} ${src} replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE ${ARG_DEPS} spdlog::spdlog formsim_options)
    target_compile_definitions(fuzz_replay_${name} PRIVATE ${defs})
    add_test(NAME fuzz_replay.${name}
             COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
endfunction()

formsim_add_fuzzer(world DEPS formsim::scenario)
formsim_add_fuzzer(urdf DEPS formsim::sim)
formsim_add_fuzzer(dmpc_problem DEPS formsim::control nlohmann_json::nlohmann_json)
formsim_add_fuzzer(exchange DEPS formsim::runner)
if(TARGET formsim_render)
  formsim_add_fuzzer(run_data DEPS formsim::render)
endif()
