smartway_library(sim
  SOURCES agent.cpp glb_writer.cpp house_generator.cpp navmesh.cpp renderer.cpp scene.cpp
  DEPS smartway_core embree assimp::assimp smartway_recast)
