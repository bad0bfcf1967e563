smartway_library(eval SOURCES vln_metrics.cpp waypoint_metrics.cpp DEPS smartway_core)
