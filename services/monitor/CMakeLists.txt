# The monitor service: its core (no DDS, no Protobuf, no simulator), its output formats, the
# bus adapter, and the live views: the Foxglove WebSocket server and the web ground station.
find_package(nlohmann_json 3 REQUIRED)
coopnav_library(NAME monitor_service
  SOURCES src/core.cpp src/report.cpp src/node.cpp src/foxglove.cpp src/station.cpp src/web_station.cpp
  PUBLIC_LIBS coopnav::bus coopnav::service_reasons
  PRIVATE_LIBS coopnav::core coopnav::service_json coopnav::msgs coopnav::record coopnav::web
               nlohmann_json::nlohmann_json)
add_subdirectory(tests)

# The web ground station's page (web/) and uPlot's dist files (npm, pinned in tests/js), in the
# data folder: build/share/coopnav/web at every build (the build tree's binary finds it as an
# installed one does), PREFIX/share/coopnav/web on install. Nothing is fetched at run time.
set(COOPNAV_UPLOT_DIST "${PROJECT_SOURCE_DIR}/tests/js/node_modules/uplot")
add_custom_target(coopnav_web_assets ALL
  COMMAND ${CMAKE_COMMAND} -DPAGE=${CMAKE_CURRENT_SOURCE_DIR}/web -DUPLOT=${COOPNAV_UPLOT_DIST}
          -DOUT=${COOPNAV_BUILD_DATA_DIR}/web -P ${CMAKE_CURRENT_SOURCE_DIR}/web_assets.cmake
  COMMENT "web station page and uPlot into ${COOPNAV_BUILD_DATA_DIR}/web" VERBATIM)
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coopnav/web)
install(FILES ${COOPNAV_UPLOT_DIST}/dist/uPlot.iife.min.js ${COOPNAV_UPLOT_DIST}/dist/uPlot.min.css
              ${COOPNAV_UPLOT_DIST}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DATADIR}/coopnav/web/vendor OPTIONAL)
