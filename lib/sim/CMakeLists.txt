smartway_library(sim
  SOURCES agent.cpp glb_writer.cpp house_generator.cpp navmesh.cpp renderer.cpp scene.cpp
  DEPS smartway_core embree assimp::assimp smartway_recast)
# Nothing in the simulator reads errno after a math call: without errno, sqrt is one instruction
# and the renderer's loops over a ray packet vectorise (sim/renderer.cpp, shadePacket).
target_compile_options(smartway_sim PRIVATE -fno-math-errno)
