smartway_library(report
  SOURCES report.cpp
  DEPS smartway_core)
