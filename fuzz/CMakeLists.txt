# libFuzzer targets for the readers of user files (docs/reliability.md, "Fuzzing"). Configured by
# the top level with -DCLSHADE_FUZZ=ON (preset `fuzz`, or scripts/fuzz.sh): clang only, and only
# what the readers need — common/, loaders/ and the batch manifest reader — all instrumented with
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CLSHADE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-15")
endif()

set(CLSHADE_FUZZ_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${CLSHADE_FUZZ_SANITIZERS}
                    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

file(GLOB CLSHADE_FUZZ_READER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/common/*.cpp
     ${CMAKE_SOURCE_DIR}/loaders/*.cpp ${CMAKE_SOURCE_DIR}/loaders/lights/*.cpp)
add_library(clshade_fuzz_readers STATIC ${CLSHADE_FUZZ_READER_SOURCES}
            ${CMAKE_SOURCE_DIR}/host/app/batch_manifest.cpp
            ${CMAKE_SOURCE_DIR}/host/app/camera_path.cpp)
target_include_directories(clshade_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(clshade_fuzz_readers
                      PUBLIC glm::glm tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json
                             OpenImageIO::OpenImageIO Threads::Threads
                      PRIVATE FastFloat::fast_float)

foreach(target obj mtl scene manifest)
  add_executable(${target}_fuzzer ${target}_fuzzer.cpp)
  target_link_libraries(${target}_fuzzer PRIVATE clshade_fuzz_readers)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer,${CLSHADE_FUZZ_SANITIZERS})
  set_target_properties(${target}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
