cmake_minimum_required(VERSION 3.20)
project(clshade VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CLSHADE_BUILD_TESTS "Build the test suite" ON)
option(CLSHADE_BUILD_BENCH "Build clshade-bench" ON)
# Sanitizer builds (CMakePresets.json: asan-ubsan, tsan; docs/reliability.md): every target is
# compiled and linked with -fsanitize=<list>, e.g. "address,undefined" or "thread".
set(CLSHADE_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
if(CLSHADE_SANITIZE)
  add_compile_options(-fsanitize=${CLSHADE_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${CLSHADE_SANITIZE})
  # Linked into every executable: the runtimes' default options and suppression files. An object
  # library, not a source file with properties: source properties hold only in the directory
  # that sets them, so the executables of tests/ got the file without its definitions (no
  # suppressions) until stop 20.
  add_library(clshade_sanitizer_options OBJECT cmake/sanitizer_options.cpp)
  target_compile_definitions(clshade_sanitizer_options PRIVATE
    CLSHADE_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/scripts/sanitizers/lsan.supp"
    CLSHADE_TSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/scripts/sanitizers/tsan.supp")
  set(CLSHADE_SANITIZER_SOURCES $<TARGET_OBJECTS:clshade_sanitizer_options>)
endif()
# Fuzzing (preset `fuzz`, clang): builds only fuzz/'s libFuzzer targets and the loader sources they
# read, nothing that needs OpenCL or Embree.
option(CLSHADE_FUZZ "Build only the libFuzzer targets of fuzz/ (clang)" OFF)

find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO config names /usr/include/opencv4 even when OpenCV's headers are not
# installed (clshade does not use OpenCV); drop the missing path instead of pulling in OpenCV.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_includes)
  set(_oiio_existing)
  foreach(_dir IN LISTS _oiio_includes)
    if(EXISTS "${_dir}" OR _dir MATCHES "\\$<")
      list(APPEND _oiio_existing "${_dir}")
    endif()
  endforeach()
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES
                        "${_oiio_existing}")
endif()
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(FastFloat REQUIRED)  # libfast-float-dev (header-only): the OBJ reader's numbers
find_package(Threads REQUIRED)
if(CLSHADE_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
find_package(OpenCL REQUIRED)
find_package(OpenCLHeadersCpp QUIET)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenMP REQUIRED)

set(CLSHADE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter)

# --- kernels: OpenCL C sources embedded at build time (a real dependency on every .cl/.h) -----
file(GLOB CLSHADE_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_SOURCE_DIR}/kernels/*.h ${CMAKE_SOURCE_DIR}/kernels/lights/*.h)
list(SORT CLSHADE_KERNEL_FILES)
string(REPLACE ";" "|" CLSHADE_KERNEL_FILES_ARG "${CLSHADE_KERNEL_FILES}")
set(CLSHADE_EMBEDDED ${CMAKE_BINARY_DIR}/generated/kernels_embedded.cpp)
add_custom_command(
  OUTPUT ${CLSHADE_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${CLSHADE_EMBEDDED} -DROOT=${CMAKE_SOURCE_DIR}/kernels
          "-DFILES=${CLSHADE_KERNEL_FILES_ARG}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${CLSHADE_KERNEL_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

# The layout tells the data flow; arrows point down only (docs/design.md, "Layout"):
#   host/app (pipeline, commands) -> host/validate, host/gpu, host/raster -> reference, loaders
#   -> common. The reference reads loaders' types and nothing of host.

# --- common: errors, constants, files, parallel loops, timers (below everything) ----------------
file(GLOB CLSHADE_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/common/*.cpp)
add_library(clshade_common STATIC ${CLSHADE_COMMON_SOURCES})
target_include_directories(clshade_common PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(clshade_common PUBLIC Threads::Threads)
target_compile_options(clshade_common PRIVATE ${CLSHADE_WARNINGS})

# --- loaders: OBJ/MTL, scene JSON, light units, images -> Scene ----------------------------------
file(GLOB CLSHADE_LOADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/loaders/*.cpp
     ${CMAKE_SOURCE_DIR}/loaders/lights/*.cpp)
add_library(clshade_loaders STATIC ${CLSHADE_LOADER_SOURCES})
target_include_directories(clshade_loaders PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(clshade_loaders PUBLIC clshade_common glm::glm tinyobjloader::tinyobjloader
                      nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
target_compile_options(clshade_loaders PRIVATE ${CLSHADE_WARNINGS})
target_link_libraries(clshade_loaders PRIVATE FastFloat::fast_float)

# --- reference: scalar double-precision shading, written from SPEC §3 alone ---------------------
file(GLOB CLSHADE_REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/reference/*.cpp
     ${CMAKE_SOURCE_DIR}/reference/lights/*.cpp)
add_library(clshade_reference STATIC ${CLSHADE_REFERENCE_SOURCES})
target_include_directories(clshade_reference PUBLIC ${CMAKE_SOURCE_DIR})
# Embree: SPEC §3.5's exact visibility (occlusion rays), the reference's own.
target_link_libraries(clshade_reference PUBLIC clshade_loaders glm::glm embree Threads::Threads)
target_compile_options(clshade_reference PRIVATE ${CLSHADE_WARNINGS})

# --- host/raster: the visibility buffer, and its Embree cross-check (no OpenCL) -----------------
file(GLOB CLSHADE_RASTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/raster/*.cpp)
add_library(clshade_raster STATIC ${CLSHADE_RASTER_SOURCES})
target_include_directories(clshade_raster PUBLIC ${CMAKE_SOURCE_DIR})
# clshade_reference: the alpha cut-out (coverage.cpp) filters map_d with the reference's lookup.
target_link_libraries(clshade_raster PUBLIC clshade_loaders clshade_reference glm::glm embree
                      Threads::Threads)
target_compile_options(clshade_raster PRIVATE ${CLSHADE_WARNINGS})
# The rasterizer never unmasks floating-point exceptions, so the compiler may evaluate both sides
# of a select (a division included) and vectorize the depth mode's span loop; no value changes.
set_source_files_properties(${CMAKE_SOURCE_DIR}/host/raster/raster.cpp PROPERTIES
                            COMPILE_OPTIONS -fno-trapping-math)

# --- host/validate: SPEC §6 metrics, approximation errors, heatmap, HTML report (no OpenCL) -----
file(GLOB CLSHADE_VALIDATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/validate/*.cpp)
add_library(clshade_validate STATIC ${CLSHADE_VALIDATE_SOURCES})
target_include_directories(clshade_validate PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(clshade_validate PUBLIC clshade_reference clshade_loaders glm::glm
                      nlohmann_json::nlohmann_json)
target_compile_options(clshade_validate PRIVATE ${CLSHADE_WARNINGS})

# --- host/gpu + host/app: OpenCL runtime, passes, the frame pipeline, commands ------------------
file(GLOB CLSHADE_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/gpu/*.cpp
     ${CMAKE_SOURCE_DIR}/host/gpu/lights/*.cpp ${CMAKE_SOURCE_DIR}/host/app/*.cpp)
list(REMOVE_ITEM CLSHADE_HOST_SOURCES ${CMAKE_SOURCE_DIR}/host/app/main.cpp)
add_library(clshade_core STATIC ${CLSHADE_HOST_SOURCES} ${CLSHADE_EMBEDDED})
target_include_directories(clshade_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(clshade_core PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_TARGET_OPENCL_VERSION=120
                           CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(clshade_core PUBLIC clshade_validate clshade_loaders clshade_reference
                      clshade_raster OpenCL::OpenCL glm::glm OpenImageIO::OpenImageIO
                      nlohmann_json::nlohmann_json embree Threads::Threads OpenMP::OpenMP_CXX)
target_compile_options(clshade_core PRIVATE ${CLSHADE_WARNINGS})

add_executable(clshade host/app/main.cpp ${CLSHADE_SANITIZER_SOURCES})
target_link_libraries(clshade PRIVATE clshade_core CLI11::CLI11)
target_compile_options(clshade PRIVATE ${CLSHADE_WARNINGS})
set_target_properties(clshade PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(CLSHADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CLSHADE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- tools: the LTC fit that generates kernels/ltc_table.h (docs/area_lights.md; not run by tests)
add_executable(ltc_fit tools/ltc_fit.cpp)
target_link_libraries(ltc_fit PRIVATE Threads::Threads)
target_compile_options(ltc_fit PRIVATE ${CLSHADE_WARNINGS})
set_target_properties(ltc_fit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
