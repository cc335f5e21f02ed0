# server: one library per layer, each linking only the layers below it:
#
#   simcore < study < store < jobs < api < http < cli
#
# Every layer's headers are included as "<layer>/<file>.h". A layer's include
# directory exposes that layer alone (build/layers/<layer>/<layer> is a link
# to server/<layer>), so a library sees the headers of the layers it links and
# no others: an include that points up the layers fails to compile.
# tests/check_layers.sh checks the same rule over the sources.

set(PLATOONLAB_LAYER_ROOT ${CMAKE_BINARY_DIR}/layers)

# platoonlab_layer(NAME SOURCES... LINKS libs...): library platoonlab_NAME of
# server/NAME/*.cc, exposing server/NAME/ as "NAME/...".
function(platoonlab_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  file(MAKE_DIRECTORY ${PLATOONLAB_LAYER_ROOT}/${name})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${name}
       ${PLATOONLAB_LAYER_ROOT}/${name}/${name} SYMBOLIC)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cc)
  add_library(platoonlab_${name} STATIC ${sources} ${L_SOURCES})
  target_include_directories(platoonlab_${name} PUBLIC ${PLATOONLAB_LAYER_ROOT}/${name})
  target_link_libraries(platoonlab_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
endfunction()

find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags (OpenSSL, zlib,
# Brotli support) must match the header's ABI. Only server/http/ includes it.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(OpenSSL REQUIRED)

# study/: the domain (spec, plan, status, stored row, request hash, clock).
platoonlab_layer(study PUBLIC simcore nlohmann_json::nlohmann_json
                 PRIVATE OpenSSL::Crypto)

# store/: the only SQL; migrations embedded from migrations/NNNN_*.sql.
file(GLOB MIGRATION_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/migrations/*.sql)
set(EMBEDDED_MIGRATIONS ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
add_custom_command(
  OUTPUT ${EMBEDDED_MIGRATIONS}
  COMMAND ${CMAKE_COMMAND} -DMIGRATIONS_DIR=${CMAKE_SOURCE_DIR}/migrations
          -DOUT=${EMBEDDED_MIGRATIONS} -P ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  DEPENDS ${MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/store/embed_migrations.cmake
  COMMENT "Embedding migrations/")
platoonlab_layer(store SOURCES ${EMBEDDED_MIGRATIONS}
                 PUBLIC platoonlab_study SQLite::SQLite3 Threads::Threads)

# jobs/: the scheduler, the executors, the study service, the CLI's runner.
platoonlab_layer(jobs PUBLIC platoonlab_store Threads::Threads)

# api/: JSON <-> domain and HTTP semantics, on the service's own request types.
platoonlab_layer(api PUBLIC platoonlab_jobs)

# http/: cpp-httplib behind the service's own wall (zlib: its own gzip).
find_package(ZLIB REQUIRED)
platoonlab_layer(http PUBLIC platoonlab_api PRIVATE PkgConfig::HTTPLIB ZLIB::ZLIB)

# cli/: the one binary, build/platoonlab (scripts and benchmarks rely on that path).
file(MAKE_DIRECTORY ${PLATOONLAB_LAYER_ROOT}/cli)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/cli ${PLATOONLAB_LAYER_ROOT}/cli/cli SYMBOLIC)
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(platoonlab ${CLI_SOURCES})
target_include_directories(platoonlab PRIVATE ${PLATOONLAB_LAYER_ROOT}/cli)
target_link_libraries(platoonlab PRIVATE platoonlab_http)

# bench/server_bench.sh drives this: latency under polling while a study runs.
add_executable(platoonlab_bench ${CMAKE_SOURCE_DIR}/bench/server_bench.cc)
target_link_libraries(platoonlab_bench PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      Threads::Threads)
