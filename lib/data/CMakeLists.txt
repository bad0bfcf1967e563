smartway_library(data
  SOURCES baselines.cpp dataset_builder.cpp hdf5_util.cpp nav_graph.cpp nav_graph_io.cpp targets.cpp visualize.cpp waypoint_store.cpp
  DEPS smartway_sim ${HDF5_C_LIBRARIES})
target_include_directories(smartway_data SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
