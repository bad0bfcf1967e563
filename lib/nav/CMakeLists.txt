smartway_library(nav
  SOURCES episode.cpp
  DEPS smartway_core smartway_sim smartway_eval ZLIB::ZLIB)
