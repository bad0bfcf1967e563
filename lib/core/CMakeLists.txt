smartway_library(core
  SOURCES atomic_file.cpp base64.cpp camera_rig.cpp config.cpp cpu.cpp cpu_budget.cpp fault.cpp image.cpp json_io.cpp json_text.cpp jsonl.cpp mapped_file.cpp plot.cpp polar_grid.cpp progress.cpp result_settings.cpp run.cpp thread_pool.cpp
  DEPS yaml-cpp spdlog::spdlog fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json ZLIB::ZLIB
       Threads::Threads opencv_core opencv_imgproc opencv_imgcodecs)
# Linked as an object into every executable (cmake/SmartwayHelpers.cmake): core/heap.h's policy
# is set before main.
add_library(smartway_heap OBJECT heap.cpp)
target_include_directories(smartway_heap PRIVATE ${PROJECT_SOURCE_DIR}/lib)
