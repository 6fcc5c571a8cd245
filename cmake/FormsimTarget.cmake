# Common settings for every formsim target. Determinism: no fast-math and no FMA contraction,
# so a world file and a seed give the same bytes on every build of this machine kind.
add_library(formsim_options INTERFACE)
target_compile_options(formsim_options INTERFACE
  -Wall -Wextra -Wpedantic -Wno-unused-parameter -Wno-missing-field-initializers
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  -ffp-contract=off -fno-fast-math)
if(FORMSIM_SANITIZE)
  target_compile_options(formsim_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(formsim_options INTERFACE -fsanitize=address,undefined)
endif()
# The fuzzing build (preset fuzz, clang): every formsim target instrumented for libFuzzer's coverage and
# checked by ASan and UBSan; undefined behaviour aborts (a finding) instead of printing and going on.
if(FORMSIM_BUILD_FUZZERS)
  target_compile_options(formsim_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(formsim_options INTERFACE -fsanitize=address,undefined)
endif()

# formsim_add_module(NAME SOURCES ... DEPS ...): one library target per module with its own
# include/ directory, so a module sees only the headers of the modules it links.
function(formsim_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(formsim_${name} ${ARG_SOURCES})
  add_library(formsim::${name} ALIAS formsim_${name})
  target_include_directories(formsim_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(formsim_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE formsim_options ${ARG_PRIVATE_DEPS})
  target_compile_features(formsim_${name} PUBLIC cxx_std_20)  # the headers need C++20 (std::span, ...)
  set_target_properties(formsim_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY FORMSIM_MODULES formsim_${name})
endfunction()
