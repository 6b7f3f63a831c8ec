# libFuzzer harnesses, one per reader (OBJ, PLY, OFF, STL, normals text), built with clang and
# -fsanitize=fuzzer,address,undefined over the I/O sources only (src/io). Two ways in:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja     (standalone: what scripts/fuzz.sh does)
#   CC=clang CXX=clang++ cmake -S . -B build-x -DRGNF_BUILD_FUZZERS=ON   (from the top level)
cmake_minimum_required(VERSION 3.20)
if(NOT DEFINED PROJECT_NAME)
  project(rgnf_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  get_filename_component(RGNF_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
else()
  set(RGNF_ROOT ${PROJECT_SOURCE_DIR})
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "The fuzzers need clang with libFuzzer: configure with CC=clang CXX=clang++")
endif()

set(RGNF_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The readers and writers and nothing else (no TBB, CHOLMOD, ...): fast to build, small to fuzz.
file(GLOB RGNF_FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${RGNF_ROOT}/src/io/*.cpp ${RGNF_ROOT}/src/io/detail/*.cpp
     ${RGNF_ROOT}/src/detail/memory.cpp)
add_library(rgnf_fuzz_io STATIC ${RGNF_FUZZ_IO_SOURCES})
target_include_directories(rgnf_fuzz_io PUBLIC ${RGNF_ROOT}/include PRIVATE ${RGNF_ROOT}/src)
target_link_libraries(rgnf_fuzz_io PUBLIC Eigen3::Eigen)
target_compile_options(rgnf_fuzz_io PRIVATE ${RGNF_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)

foreach(reader obj ply off stl normals)
  add_executable(fuzz_${reader} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE rgnf_fuzz_io)
  target_compile_options(fuzz_${reader} PRIVATE ${RGNF_FUZZ_SANITIZERS} -fsanitize=fuzzer)
  target_link_options(fuzz_${reader} PRIVATE ${RGNF_FUZZ_SANITIZERS} -fsanitize=fuzzer)
endforeach()
