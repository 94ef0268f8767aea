# The virtual terminal: the VT node (pure, over CAN frames) and its HTTP screen.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(EHSTEER_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(EHSTEER_WEB_FILES index.html app.js style.css)
list(TRANSFORM EHSTEER_WEB_FILES PREPEND ${EHSTEER_WEB_DIR}/ OUTPUT_VARIABLE web_deps)
string(REPLACE ";" "," web_files "${EHSTEER_WEB_FILES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DDIR=${EHSTEER_WEB_DIR} -DFILES=${web_files}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${web_deps} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the VT page (web/)"
  VERBATIM)

add_library(ehsteer_vt STATIC vt_node.cc vt_server.cc ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
target_include_directories(ehsteer_vt PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ehsteer_vt PUBLIC ehsteer_ecu nlohmann_json::nlohmann_json PRIVATE PkgConfig::HTTPLIB fmt::fmt Threads::Threads)

ehsteer_add_tests(vt_tests
  SOURCES test/vt_node_test.cc test/vt_server_test.cc
  LIBS ehsteer_vt PkgConfig::HTTPLIB)
