smartway_library(eval SOURCES waypoint_metrics.cpp DEPS smartway_core)
