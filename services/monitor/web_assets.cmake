# cmake -DPAGE=<web/> -DUPLOT=<node_modules/uplot> -DOUT=<data folder>/web -P web_assets.cmake:
# the page's files and uPlot's dist files into OUT (copied only when changed). Without uPlot
# (npm ci not run) the page is copied alone and the monitor warns that it has no plots.
file(GLOB _page RELATIVE "${PAGE}" "${PAGE}/*")
file(MAKE_DIRECTORY "${OUT}/vendor")
foreach(f IN LISTS _page)
  execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PAGE}/${f}" "${OUT}/${f}")
endforeach()
if(EXISTS "${UPLOT}/dist/uPlot.iife.min.js")
  foreach(f IN ITEMS dist/uPlot.iife.min.js dist/uPlot.min.css LICENSE)
    execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${UPLOT}/${f}" "${OUT}/vendor/")
  endforeach()
else()
  message(STATUS "web station: ${UPLOT} is absent (scripts/setup runs npm ci in tests/js): no plots")
endif()
