# server: the CLI and (later) the HTTP service around simcore.
#   cli/ -> api/ (JSON <-> config) -> jobs/ -> store/ (the only SQL).
file(GLOB MIGRATION_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/migrations/*.sql)
set(EMBEDDED_MIGRATIONS ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
add_custom_command(
  OUTPUT ${EMBEDDED_MIGRATIONS}
  COMMAND ${CMAKE_COMMAND} -DMIGRATIONS_DIR=${CMAKE_SOURCE_DIR}/migrations
          -DOUT=${EMBEDDED_MIGRATIONS} -P ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  DEPENDS ${MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  COMMENT "Embedding migrations/")

file(GLOB SERVER_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/store/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/api/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/http/*.cc)
add_library(platoonlab_server STATIC ${SERVER_LIB_SOURCES} ${EMBEDDED_MIGRATIONS})
target_include_directories(platoonlab_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Debian's cpp-httplib is a compiled library; its pkg-config flags (OpenSSL, zlib,
# Brotli support) must match the header's ABI. Only server/http/ includes it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(OpenSSL REQUIRED)
target_link_libraries(platoonlab_server PUBLIC simcore SQLite::SQLite3
                      nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(platoonlab ${CLI_SOURCES})
target_link_libraries(platoonlab PRIVATE platoonlab_server)

# bench/server_bench.sh drives this: latency under polling while a study runs.
add_executable(platoonlab_bench ${CMAKE_SOURCE_DIR}/bench/server_bench.cc)
target_link_libraries(platoonlab_bench PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      Threads::Threads)
