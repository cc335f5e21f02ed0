# libFuzzer harnesses (configured only with -DPLATOONLAB_FUZZ=ON): one
# executable per harness, build-fuzz/fuzz_<name>, each linking the one layer
# library it exercises. tests/fuzz/run.sh builds and runs them over the seed
# corpora of tests/fuzz/<name>/.
set(PLATOONLAB_FUZZERS)
function(platoonlab_fuzzer name library)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cc)
  target_link_libraries(fuzz_${name} PRIVATE ${library})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set(PLATOONLAB_FUZZERS ${PLATOONLAB_FUZZERS} fuzz_${name} PARENT_SCOPE)
endfunction()

platoonlab_fuzzer(study_request platoonlab_api)
platoonlab_fuzzer(query platoonlab_api)
platoonlab_fuzzer(router platoonlab_api)
platoonlab_fuzzer(summary_json platoonlab_api)
platoonlab_fuzzer(record_codec platoonlab_api)
add_custom_target(fuzzers DEPENDS ${PLATOONLAB_FUZZERS})
