find_package(GTest REQUIRED)
include(GoogleTest)

# tests/simcore/*_test.cc: the model, one binary.
file(GLOB SIMCORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simcore/*_test.cc)
add_executable(simcore_tests ${SIMCORE_TEST_SOURCES})
target_include_directories(simcore_tests PRIVATE ${CMAKE_SOURCE_DIR}/simcore/src)
target_link_libraries(simcore_tests PRIVATE simcore GTest::gtest_main Threads::Threads)
gtest_discover_tests(simcore_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS simcore)

# tests/study/*_test.cc: the study domain (spec validation, status, plan, hash).
file(GLOB STUDY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/*_test.cc)
add_executable(study_tests ${STUDY_TEST_SOURCES})
target_link_libraries(study_tests PRIVATE platoonlab_study GTest::gtest_main)
gtest_discover_tests(study_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS study)

# tests/jobs/*_test.cc: the local runner and the executor seam.
file(GLOB JOBS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*_test.cc)
add_executable(jobs_tests ${JOBS_TEST_SOURCES})
target_link_libraries(jobs_tests PRIVATE platoonlab_api GTest::gtest_main)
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

# A real single-node Slurm cluster started by the script (needs root; exits 77,
# skipped, otherwise).
add_test(NAME slurm_executor
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh $<TARGET_FILE:platoonlab>)
set_tests_properties(slurm_executor PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/CMakeLists.txt)
  add_subdirectory(web)
endif()
