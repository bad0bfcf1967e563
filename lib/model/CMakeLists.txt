smartway_library(model
  SOURCES checkpoint.cpp checkpoint_file.cpp encoders.cpp int8_linear.cpp nms.cpp panorama_predictor.cpp parallel.cpp predictor.cpp torchscript_export.cpp torch_archive.cpp waypoint_model.cpp weights.cpp
  DEPS smartway_core
  TORCH)
# Linked as an object into every torch executable (smartway_use_torch): LibTorch's threads follow
# the Run's thread count there.
add_library(smartway_torch_threads OBJECT torch_threads.cpp)
target_link_libraries(smartway_torch_threads PRIVATE smartway_core ${TORCH_LIBRARIES})
# model/parallel.cpp opens libgomp's parallel regions itself where LibTorch runs on OpenMP.
if(SMARTWAY_GOMP_LIBRARY)
  target_link_libraries(smartway_model PRIVATE ${SMARTWAY_GOMP_LIBRARY})
endif()
