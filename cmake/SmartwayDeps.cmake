# Third-party dependencies, all from Debian packages (scripts/install_deps.sh installs them).
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(Torch REQUIRED)
# A LibTorch built on OpenMP runs at::parallel_for's region only in sources compiled with OpenMP
# against its runtime, libgomp; model/parallel.cpp opens libgomp's regions itself and links it.
find_file(SMARTWAY_ATEN_CONFIG ATen/Config.h PATHS ${TORCH_INCLUDE_DIRS} NO_DEFAULT_PATH REQUIRED)
file(STRINGS ${SMARTWAY_ATEN_CONFIG} aten_on_openmp REGEX "define AT_PARALLEL_OPENMP 1")
if(aten_on_openmp)
  find_library(SMARTWAY_GOMP_LIBRARY NAMES gomp libgomp.so.1 REQUIRED)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# Debian's Recast/Detour ships no CMake or pkg-config files: find the headers and libraries by name.
find_path(RECAST_INCLUDE_DIR Recast.h PATH_SUFFIXES recastnavigation REQUIRED)
find_library(RECAST_LIBRARY Recast REQUIRED)
find_library(DETOUR_LIBRARY Detour REQUIRED)
add_library(smartway_recast INTERFACE)
target_include_directories(smartway_recast SYSTEM INTERFACE ${RECAST_INCLUDE_DIR})
target_link_libraries(smartway_recast INTERFACE ${DETOUR_LIBRARY} ${RECAST_LIBRARY})

# One precompiled <torch/torch.h> that every torch target reuses (see smartway_use_torch).
add_library(smartway_torch_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/torch_pch.cpp)
target_link_libraries(smartway_torch_pch PUBLIC ${TORCH_LIBRARIES})
target_precompile_headers(smartway_torch_pch PUBLIC <torch/torch.h>)
# clang writes the headers' modification times into the precompiled header, so each build
# directory's header differs and ccache misses every torch source; without them it hits
# (ccache's manual, "Precompiled headers").
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(smartway_torch_pch PRIVATE -Xclang -fno-pch-timestamp)
endif()
