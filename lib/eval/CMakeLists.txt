smartway_library(eval SOURCES records.cpp vln_metrics.cpp waypoint_metrics.cpp DEPS smartway_core)
