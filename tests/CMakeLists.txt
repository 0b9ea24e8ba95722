# Tests sit in tests/<area>_<what>_test.cpp; each file is its own GoogleTest executable, linked
# against the narrowest library its area needs:
#   loaders_*   -> clshade_loaders        reference_*  -> clshade_reference
#   raster_*    -> clshade_raster + Embree (the cross-check)
#   anything else -> clshade_core (OpenCL, kernels, commands)
find_package(GTest REQUIRED)
include(GoogleTest)

set(CLSHADE_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
# Tests keep PoCL's kernel cache and clshade's program-binary cache inside the build tree.
set(CLSHADE_TEST_POCL_CACHE ${CMAKE_BINARY_DIR}/pocl-cache)
set(CLSHADE_TEST_PROGRAM_CACHE ${CMAKE_BINARY_DIR}/clshade-cache)
file(MAKE_DIRECTORY ${CLSHADE_TEST_POCL_CACHE} ${CLSHADE_TEST_PROGRAM_CACHE})

file(GLOB CLSHADE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# tests/support/kernel_*.cpp need OpenCL (clshade_core); the rest only the Scene model.
file(GLOB CLSHADE_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
file(GLOB CLSHADE_TEST_KERNEL_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/kernel_*.cpp)
list(REMOVE_ITEM CLSHADE_TEST_SUPPORT ${CLSHADE_TEST_KERNEL_SUPPORT})
add_library(clshade_test_support STATIC ${CLSHADE_TEST_SUPPORT})
target_include_directories(clshade_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(clshade_test_support PUBLIC clshade_loaders GTest::gtest)
add_library(clshade_test_kernel_support STATIC ${CLSHADE_TEST_KERNEL_SUPPORT})
target_link_libraries(clshade_test_kernel_support PUBLIC clshade_core clshade_test_support)

foreach(src IN LISTS CLSHADE_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test_environment.cpp
                 ${CLSHADE_SANITIZER_SOURCES})
  if(name MATCHES "^loaders_")
    target_link_libraries(${name} PRIVATE clshade_loaders)
  elseif(name MATCHES "^reference_")
    target_link_libraries(${name} PRIVATE clshade_reference)
  elseif(name MATCHES "^raster_")
    target_link_libraries(${name} PRIVATE clshade_raster embree)
  else()
    target_link_libraries(${name} PRIVATE clshade_test_kernel_support clshade_core)
  endif()
  target_link_libraries(${name} PRIVATE clshade_test_support GTest::gtest GTest::gtest_main
                        GTest::gmock)
  target_compile_definitions(${name} PRIVATE CLSHADE_TEST_DATA="${CLSHADE_TEST_DATA}"
                             CLSHADE_TEST_POCL_CACHE="${CLSHADE_TEST_POCL_CACHE}"
                             CLSHADE_TEST_PROGRAM_CACHE="${CLSHADE_TEST_PROGRAM_CACHE}"
                             CLSHADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             CLSHADE_BINARY="$<TARGET_FILE:clshade>")
  target_compile_options(${name} PRIVATE ${CLSHADE_WARNINGS})
  add_dependencies(${name} clshade)
  if(name STREQUAL "kernel_texture_oiio_test" AND CLSHADE_SANITIZE MATCHES "address")
    # OpenImageIO 2.4's TextureSystem::destroy deletes its TextureSystemImpl (184 bytes) through
    # a pointer of another type, which ASan reports as new-delete-type-mismatch inside
    # libOpenImageIO (stop 20's asan-ubsan run). Only this test makes a TextureSystem (as the
    # external check of issue 14); the check is off for it alone.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# bench_verdict_test runs clshade-bench with a deliberately broken kernel. bench/ is added after
# tests/, so the target does not exist yet at this point: CLSHADE_BUILD_BENCH decides, and the
# dependency and the generator expression resolve at generate time. Without it the test skips.
if(CLSHADE_BUILD_BENCH AND TARGET bench_verdict_test)
  add_dependencies(bench_verdict_test clshade-bench)
  target_compile_definitions(bench_verdict_test PRIVATE
                             CLSHADE_BENCH_BINARY="$<TARGET_FILE:clshade-bench>")
endif()

# Mutation testing of the kernels (scripts/mutate.py, docs/testing.md): every mutant in
# scripts/mutants/kernels.txt must make one of the kernel test executables above fail. It loads
# the mutants through CLSHADE_KERNEL_DIR, so it needs no build of its own; each mutant gets its
# own temporary caches. Each mutant first runs the one test that killed it last time (its
# `killed-by:` line), and the full list only if that passes: 98 mutants in 417 s alone on the
# idle AMD Zen 3 of stop 22 (911 s without the hints); the timeout leaves room for a slower or
# busier machine.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME KernelMutants.AllKilled
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/mutate.py
                   --build ${CMAKE_BINARY_DIR} --jobs 2)
  # COST: ctest -j starts it first, so the rest of the suite runs beside it instead of after it.
  set_tests_properties(KernelMutants.AllKilled PROPERTIES TIMEOUT 1800 COST 10000 LABELS mutation)
  # The killed-by hints (scripts/mutate.py) change only the speed: a stale one still ends in the
  # full run's verdict, and --update-hints rewrites it.
  add_test(NAME KernelMutants.HintsNeverDecideTheVerdict
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mutate_hints_test.py
                   ${CMAKE_BINARY_DIR})
  set_tests_properties(KernelMutants.HintsNeverDecideTheVerdict PROPERTIES TIMEOUT 300
                       LABELS mutation)
endif()

# Formatting (.clang-format): every C++ and OpenCL source as clang-format writes it
# (scripts/check_format.sh lists the files that are not, with the command that fixes them).
add_test(NAME Format.TreeIsClangFormatted COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check_format.sh)

# The cluster recipes of docs/batch.md run for real (tests/cluster/cluster_recipes_test.py): a
# one-node Slurm cluster started by the test (root, munge and slurm-wlm installed; else skipped
# with the reason) and the GNU parallel recipe. About 40 s and 20 s on 2 cores.
if(Python3_Interpreter_FOUND)
  foreach(which slurm parallel)
    if(which STREQUAL "slurm")
      set(test_name Cluster.SlurmArrayCancelAndResubmit)
    else()
      set(test_name Cluster.GnuParallelRecipe)
    endif()
    add_test(NAME ${test_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster_recipes_test.py
                     ${which} --clshade $<TARGET_FILE:clshade> --source ${CMAKE_SOURCE_DIR})
    set_tests_properties(${test_name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cluster)
  endforeach()
endif()

# A short fuzz run (docs/reliability.md, "Fuzzing"). The build builds fuzz/'s libFuzzer targets
# with clang 15 in a build folder of their own (build/fuzz-build: only the readers' sources, with
# ASan + UBSan; an ExternalProject of this same source tree with CLSHADE_FUZZ=ON), and
# Fuzz.ShortRun runs each target for 12 s from the committed corpus. Needs clang++-15
# (scripts/setup.sh); without it, or in a sanitizer build, neither is there.
find_program(CLSHADE_FUZZ_CXX NAMES clang++-15)
find_program(CLSHADE_FUZZ_CC NAMES clang-15)
if(CLSHADE_FUZZ_CXX AND CLSHADE_FUZZ_CC AND NOT CLSHADE_SANITIZE)
  include(ExternalProject)
  set(_fuzz_args -DCLSHADE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
                 -DCMAKE_CXX_COMPILER=${CLSHADE_FUZZ_CXX} -DCMAKE_C_COMPILER=${CLSHADE_FUZZ_CC})
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    list(APPEND _fuzz_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  ExternalProject_Add(clshade_fuzz_targets
    SOURCE_DIR ${CMAKE_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/fuzz-build
    PREFIX ${CMAKE_BINARY_DIR}/fuzz-build-ep
    CMAKE_ARGS ${_fuzz_args}
    INSTALL_COMMAND ""
    BUILD_ALWAYS 1)
  add_test(NAME Fuzz.ShortRun COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh run 12
                                      ${CMAKE_BINARY_DIR}/fuzz-build)
  set_tests_properties(Fuzz.ShortRun PROPERTIES TIMEOUT 300 COST 5000 LABELS fuzz)
else()
  message(STATUS "clang++-15 not found (or a sanitizer build): no fuzz targets, no Fuzz.ShortRun")
endif()
