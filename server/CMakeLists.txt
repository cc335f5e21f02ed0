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

# The commit the binary is built from, for the provenance of reproduce's
# claims.json and the server's claims documents (study/build_info.h; checked at
# every build, the file changes only with the commit).
set(GIT_COMMIT_CC ${CMAKE_CURRENT_BINARY_DIR}/git_commit.cc)
add_custom_target(platoonlab_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${GIT_COMMIT_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/git_commit.cmake
  BYPRODUCTS ${GIT_COMMIT_CC})

# study/: the domain (spec, plan, status, stored row, request hash, clock).
platoonlab_layer(study SOURCES ${GIT_COMMIT_CC}
                 PUBLIC simcore nlohmann_json::nlohmann_json
                 PRIVATE OpenSSL::Crypto)
add_dependencies(platoonlab_study platoonlab_git_commit)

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
# reproduce's report.html inlines the dashboard's Vega libraries and chart specs.
set(WEB_DIR ${CMAKE_SOURCE_DIR}/web)
set(REPORT_SCRIPTS
    vega=${WEB_DIR}/node_modules/vega/build/vega.min.js
    vega-lite=${WEB_DIR}/node_modules/vega-lite/build/vega-lite.min.js
    vega-embed=${WEB_DIR}/node_modules/vega-embed/build/vega-embed.min.js
    format.js=${WEB_DIR}/js/format.js
    summary.js=${WEB_DIR}/js/summary.js
    specs/base.js=${WEB_DIR}/js/specs/base.js
    specs/study.js=${WEB_DIR}/js/specs/study.js)
if(NOT EXISTS ${WEB_DIR}/node_modules/vega/build/vega.min.js)
  message(WARNING "web/node_modules is missing (run `npm ci` in web/): "
                  "report.html will have tables but no figures until it is there "
                  "(the next build after `npm ci` embeds it; no re-run of CMake needed)")
endif()
string(REPLACE ";" "\\;" REPORT_SCRIPTS_ARG "${REPORT_SCRIPTS}")
set(EMBEDDED_REPORT ${CMAKE_CURRENT_BINARY_DIR}/embedded_report_scripts.cc)
# Run at every build, not only when a file CMake knew of at configure time
# changed: a build configured before web/node_modules existed picks up the
# Vega libraries at the first build after `npm ci` (the output is rewritten
# only when it changes, so nothing recompiles otherwise).
add_custom_target(platoonlab_report_scripts
  COMMAND ${CMAKE_COMMAND} "-DFILES=${REPORT_SCRIPTS_ARG}" -DOUT=${EMBEDDED_REPORT}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/embed_report.cmake
  BYPRODUCTS ${EMBEDDED_REPORT}
  COMMENT "Embedding the report's scripts (web/node_modules, web/js)")
add_executable(platoonlab ${CLI_SOURCES} ${EMBEDDED_REPORT})
add_dependencies(platoonlab platoonlab_report_scripts)
target_include_directories(platoonlab PRIVATE ${PLATOONLAB_LAYER_ROOT}/cli)
target_link_libraries(platoonlab PRIVATE platoonlab_http)

# bench/server_bench.sh drives this: latency under polling while a study runs.
add_executable(platoonlab_bench ${CMAKE_SOURCE_DIR}/bench/server_bench.cc)
target_link_libraries(platoonlab_bench PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      Threads::Threads)
