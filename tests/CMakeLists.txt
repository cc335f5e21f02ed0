find_package(GTest REQUIRED)
include(GoogleTest)

# The test binaries' own sources compile at -O1 whatever the build type: their
# compile time is GoogleTest's and JSON's templates (-O3 costs a third more),
# and what they run fast is the libraries, which keep the build type's level.
function(platoonlab_test_sources_o1 target)
  target_compile_options(${target} PRIVATE -O1)
endfunction()

# tests/simcore/*_test.cc: the model, one binary.
file(GLOB SIMCORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simcore/*_test.cc)
add_executable(simcore_tests ${SIMCORE_TEST_SOURCES})
target_include_directories(simcore_tests PRIVATE ${CMAKE_SOURCE_DIR}/simcore/src)
target_link_libraries(simcore_tests PRIVATE simcore GTest::gtest_main Threads::Threads)
# The recorded TKED step problems (tests/tools/tked_corpus.cc record writes them).
target_compile_definitions(simcore_tests PRIVATE
  TKED_CORPUS_PATH="${CMAKE_CURRENT_SOURCE_DIR}/simcore/tked_corpus.txt")
# Records, benchmarks and profiles TKED's solvers on step problems (docs/tked.md).
add_executable(tked_corpus tools/tked_corpus.cc)
target_include_directories(tked_corpus PRIVATE ${CMAKE_SOURCE_DIR}/simcore/src
                                               ${CMAKE_CURRENT_SOURCE_DIR}/simcore)
target_link_libraries(tked_corpus PRIVATE simcore)
platoonlab_test_sources_o1(simcore_tests)
gtest_discover_tests(simcore_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS simcore)

# bench/det_log_compare: simcore's deterministic log against libm's over the
# random stream's arguments (docs/model.md section 8).
add_executable(det_log_compare ${CMAKE_SOURCE_DIR}/bench/det_log_compare.cc)
target_include_directories(det_log_compare PRIVATE ${CMAKE_SOURCE_DIR}/simcore/src)
target_link_libraries(det_log_compare PRIVATE simcore)

# tests/study/*_test.cc: the study domain (spec validation, status, plan, hash).
file(GLOB STUDY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/*_test.cc)
add_executable(study_tests ${STUDY_TEST_SOURCES})
target_link_libraries(study_tests PRIVATE platoonlab_study GTest::gtest_main)
# A study's resolved configuration as stored before tked.algorithm=newton was
# the default (the "config" of a summary written then).
set(STORED_CONFIG_BEFORE_NEWTON ${CMAKE_CURRENT_SOURCE_DIR}/testdata/config_stored_before_newton.json)
target_compile_definitions(study_tests PRIVATE
  STORED_CONFIG_BEFORE_NEWTON="${STORED_CONFIG_BEFORE_NEWTON}")
platoonlab_test_sources_o1(study_tests)
gtest_discover_tests(study_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS study)

# tests/jobs/*_test.cc: the local runner and the executor seam.
file(GLOB JOBS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*_test.cc)
add_executable(jobs_tests ${JOBS_TEST_SOURCES})
target_link_libraries(jobs_tests PRIVATE platoonlab_api GTest::gtest_main)
target_compile_definitions(jobs_tests PRIVATE
  STORED_CONFIG_BEFORE_NEWTON="${STORED_CONFIG_BEFORE_NEWTON}")
platoonlab_test_sources_o1(jobs_tests)
gtest_discover_tests(jobs_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS jobs)

# The layers' include rule (docs/architecture.md), and that the check catches a
# violation; the C++ tree stays clang-formatted (.clang-format).
add_test(NAME layer_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh)
add_test(NAME layer_check_self_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh --self-test)
add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh)
# Algorithms are listed and switched on only by the catalogue
# (simcore/catalogue.h), and the check catches a switch or a list elsewhere.
add_test(NAME catalogue_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_catalogue.sh)
add_test(NAME catalogue_check_self_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_catalogue.sh --self-test)
set_tests_properties(layer_check layer_check_self_test format_check
                     catalogue_check catalogue_check_self_test
                     PROPERTIES LABELS lint TIMEOUT 120)

# The CLI's contract: exit codes, messages, outputs.
add_test(NAME cli_contract
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:platoonlab>)
set_tests_properties(cli_contract PROPERTIES LABELS cli TIMEOUT 300)

# The Python client (clients/python) against the real server, under Debian's
# /usr/bin/python3 and python3-pytest: once with pandas, once with it hidden.
add_test(NAME python_client
         COMMAND bash ${CMAKE_SOURCE_DIR}/clients/python/tests/run.sh $<TARGET_FILE:platoonlab>)
add_test(NAME python_client_no_pandas
         COMMAND bash ${CMAKE_SOURCE_DIR}/clients/python/tests/run.sh $<TARGET_FILE:platoonlab>)
set_tests_properties(python_client python_client_no_pandas PROPERTIES LABELS python TIMEOUT 300)
set_tests_properties(python_client_no_pandas PROPERTIES ENVIRONMENT PLATOONLAB_NO_PANDAS=1)
# The golden digest of the records and summaries of every algorithm and reading
# (tests/cli/golden_digests.txt; re-pin with golden_digest.sh BIN --print), and
# the same records whatever libm variant glibc selects (docs/model.md section 8).
add_test(NAME golden_digest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/golden_digest.sh $<TARGET_FILE:platoonlab>)
add_test(NAME libm_variants
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/libm_variants.sh $<TARGET_FILE:platoonlab>
                 $<TARGET_FILE:det_log_compare>)
set_tests_properties(golden_digest libm_variants PROPERTIES LABELS cli TIMEOUT 300)
# Sweeps on the command line: the grid, common random numbers, bad sweeps.
add_test(NAME cli_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_test.sh $<TARGET_FILE:platoonlab>)
set_tests_properties(cli_sweep PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cli_sensitivity
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sensitivity_test.sh $<TARGET_FILE:platoonlab>)
set_tests_properties(cli_sensitivity PROPERTIES LABELS cli TIMEOUT 300)

# A real single-node Slurm cluster started by the script (needs root; exits 77,
# skipped, otherwise).
# spool_poison writes well-formed result files with impossible values.
add_executable(spool_poison slurm/spool_poison.cc)
target_link_libraries(spool_poison PRIVATE platoonlab_jobs)
add_test(NAME slurm_executor
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:platoonlab>
                 $<TARGET_FILE:spool_poison>)
set_tests_properties(slurm_executor PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/CMakeLists.txt)
  add_subdirectory(web)
endif()

# bench/step_probe: the batched engine's limit probe, the arithmetic of an SD
# step over N lanes, once per instruction-set path (README, "Benchmarks").
foreach(path sse2 avx2 avx512)
  add_executable(step_probe_${path} ${CMAKE_SOURCE_DIR}/bench/step_probe.cc)
  target_compile_options(step_probe_${path} PRIVATE -ffp-contract=off)
endforeach()
target_compile_options(step_probe_avx2 PRIVATE -mavx2)
target_compile_options(step_probe_avx512 PRIVATE -mavx512f -mavx512dq -mavx512vl
                       -mprefer-vector-width=512)
