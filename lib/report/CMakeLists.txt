# The report's CSS and JavaScript are files of their own (assets/), compiled in as strings so
# report.html stays one self-contained file.
set(report_assets ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
add_custom_command(
  OUTPUT ${report_assets}
  COMMAND ${CMAKE_COMMAND} -DOUT=${report_assets} -DHEADER=report/report_assets.h
          -DNAMESPACE=smartway::report
          "-DASSETS=kReportCss=${CMAKE_CURRENT_SOURCE_DIR}/assets/report.css|kReportJs=${CMAKE_CURRENT_SOURCE_DIR}/assets/report.js"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  DEPENDS assets/report.css assets/report.js ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  COMMENT "Embedding the report's CSS and JavaScript"
  VERBATIM)
smartway_library(report
  SOURCES report.cpp ${report_assets}
  DEPS smartway_core smartway_eval)
