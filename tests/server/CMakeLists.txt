# The study server against a real `platoonlab serve` process on an ephemeral
# loopback port with a temporary SQLite file (one process per test).
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)
file(GLOB SERVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(server_tests ${SERVER_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/server_process.cc
               ${CMAKE_CURRENT_SOURCE_DIR}/hostile_clients.cc)
target_compile_definitions(server_tests PRIVATE
  PLATOONLAB_BINARY="$<TARGET_FILE:platoonlab>"
  PLATOONLAB_WEB_DIR="${CMAKE_SOURCE_DIR}/web"
  PLATOONLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PLATOONLAB_SANITIZER="${PLATOONLAB_SANITIZER_NAME}")
target_link_libraries(server_tests PRIVATE platoonlab_http PkgConfig::HTTPLIB ZLIB::ZLIB
                      OpenSSL::SSL SQLite::SQLite3 GTest::gtest_main Threads::Threads)
add_dependencies(server_tests platoonlab)
platoonlab_test_sources_o1(server_tests)
gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS server TIMEOUT 120)
