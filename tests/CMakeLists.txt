find_package(GTest REQUIRED)
include(GoogleTest)

# tests/simcore/*_test.cc: the model, one binary.
file(GLOB SIMCORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simcore/*_test.cc)
add_executable(simcore_tests ${SIMCORE_TEST_SOURCES})
target_include_directories(simcore_tests PRIVATE ${CMAKE_SOURCE_DIR}/simcore/src)
target_link_libraries(simcore_tests PRIVATE simcore GTest::gtest_main Threads::Threads)
gtest_discover_tests(simcore_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS simcore)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/CMakeLists.txt)
  add_subdirectory(web)
endif()
