# Dashboard tests. Both need web/node_modules (scripts/setup.sh runs `npm ci` in web/);
# the browser test also needs Debian's Chromium (scripts/setup.sh --browser).
find_program(NODE_EXECUTABLE node REQUIRED)

file(GLOB WEB_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.test.mjs)
add_test(NAME web_unit COMMAND ${NODE_EXECUTABLE} --test ${WEB_UNIT_TESTS})
set_tests_properties(web_unit PROPERTIES LABELS web TIMEOUT 120)

add_test(NAME web_browser
  COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser.test.mjs
          $<TARGET_FILE:platoonlab> ${CMAKE_SOURCE_DIR}/web ${CMAKE_BINARY_DIR})
set_tests_properties(web_browser PROPERTIES LABELS web TIMEOUT 300)

# web/js/api.js against a real server with tokens on.
add_test(NAME web_api COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/api.test.mjs $<TARGET_FILE:platoonlab>)
set_tests_properties(web_api PROPERTIES LABELS web TIMEOUT 120)

# platoonlab reproduce end to end (~100 iterations per point): the three files,
# claims.json's schema, report.html drawn offline in Chromium.
add_test(NAME web_report
  COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report.test.mjs
          $<TARGET_FILE:platoonlab> ${CMAKE_SOURCE_DIR}/web)
set_tests_properties(web_report PROPERTIES LABELS web TIMEOUT 180)

# The sweep views in Chromium (~30 s): a 1-D and a 2-D sweep study's lines and
# heatmap, the paired-difference mode, two sweep points compared, a sensitivity
# study's tornado (skipped while the server has none); screenshots in artifacts/.
add_test(NAME web_browser_sweep
  COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_browser.test.mjs
          $<TARGET_FILE:platoonlab> ${CMAKE_SOURCE_DIR}/web ${CMAKE_BINARY_DIR})
set_tests_properties(web_browser_sweep PROPERTIES LABELS web TIMEOUT 180)
