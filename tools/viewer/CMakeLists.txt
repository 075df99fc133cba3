# tools/viewer: the browser side of `uavsim view` (README.md here).
#
# uavsim_viewer_assets bundles src/ (ES modules, CSS, the HTML template) with three.js
# into ${CMAKE_BINARY_DIR}/viewer/{viewer.js,viewer.css,template.html}, which the packer
# reads. It needs node and tools/viewer/node_modules (npm ci --prefix tools/viewer, done
# by tools/setup-deps); build.mjs stops with "run tools/setup-deps" when they are missing.

find_program(UAVSIM_NODE NAMES node nodejs DOC "node, for the replay viewer's bundle and browser test")
if(NOT UAVSIM_NODE)
  message(FATAL_ERROR "tools/viewer: node was not found; run tools/setup-deps")
endif()

set(UAVSIM_VIEWER_DIR ${CMAKE_BINARY_DIR}/viewer)
set(UAVSIM_VIEWER_ASSETS
  ${UAVSIM_VIEWER_DIR}/viewer.js
  ${UAVSIM_VIEWER_DIR}/viewer.css
  ${UAVSIM_VIEWER_DIR}/template.html)
file(GLOB UAVSIM_VIEWER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.css
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.html)

add_custom_command(
  OUTPUT ${UAVSIM_VIEWER_ASSETS}
  COMMAND ${UAVSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${UAVSIM_VIEWER_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${UAVSIM_VIEWER_SOURCES}
          ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "Bundling the replay viewer (three.js) into ${UAVSIM_VIEWER_DIR}"
  VERBATIM)
add_custom_target(uavsim_viewer_assets ALL DEPENDS ${UAVSIM_VIEWER_ASSETS})

# ViewerBrowser: headless Chromium against a real run and its page. The run directory and
# the HTML are made by whoever adds this folder (uavsim run + uavsim view), in tests that
# declare FIXTURES_SETUP uavsim_viewer_page; set these before add_subdirectory() to move them.
if(BUILD_TESTING)
  set(UAVSIM_VIEWER_TEST_RUN ${CMAKE_BINARY_DIR}/viewer_test/paper_fig7 CACHE PATH "run directory ViewerBrowser checks against")
  set(UAVSIM_VIEWER_TEST_HTML ${CMAKE_BINARY_DIR}/viewer_test/paper_fig7.html CACHE FILEPATH "page ViewerBrowser opens")
  set(UAVSIM_VIEWER_TEST_ARTIFACTS ${CMAKE_BINARY_DIR}/viewer_test/screenshots CACHE PATH "where ViewerBrowser saves screenshots")
  add_test(NAME ViewerBrowser
    COMMAND ${UAVSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/test/browser_test.mjs
            --html ${UAVSIM_VIEWER_TEST_HTML}
            --run ${UAVSIM_VIEWER_TEST_RUN}
            --artifacts ${UAVSIM_VIEWER_TEST_ARTIFACTS})
  set_tests_properties(ViewerBrowser PROPERTIES
    FIXTURES_REQUIRED uavsim_viewer_page
    LABELS "viewer;browser"
    TIMEOUT 600)
endif()
