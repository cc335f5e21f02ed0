cmake_minimum_required(VERSION 3.25)
project(PlatoonLab LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

# PLATOONLAB_SANITIZE: OFF; ON or "address" (AddressSanitizer and
# UndefinedBehaviorSanitizer); "thread" (ThreadSanitizer, build-tsan/ in
# scripts/test.sh). Tests that measure time, memory or threads of a process
# read PLATOONLAB_SANITIZER_NAME (tests/server/server_process.h).
set(PLATOONLAB_SANITIZE OFF CACHE STRING "OFF, ON/address (ASan+UBSan) or thread (TSan)")
set_property(CACHE PLATOONLAB_SANITIZE PROPERTY STRINGS OFF ON address thread)
if(PLATOONLAB_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  set(PLATOONLAB_SANITIZER_NAME thread)
elseif(PLATOONLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(PLATOONLAB_SANITIZER_NAME address)
else()
  set(PLATOONLAB_SANITIZER_NAME none)
endif()

# PLATOONLAB_FUZZ: the libFuzzer harnesses of tests/fuzz/ (clang only, with
# ASan + UBSan), and only the libraries they need; tests/fuzz/run.sh drives them.
option(PLATOONLAB_FUZZ "Build only the libFuzzer harnesses (CMAKE_CXX_COMPILER=clang++)" OFF)
if(PLATOONLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PLATOONLAB_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # The libraries are instrumented for coverage; the harnesses add the driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# NLopt's C++ API (libnlopt-cxx-dev); used by the TKED controller only.
find_path(NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)
find_library(NLOPT_CXX_LIBRARY nlopt_cxx REQUIRED)
add_library(nlopt_cxx INTERFACE)
target_include_directories(nlopt_cxx INTERFACE ${NLOPT_INCLUDE_DIR})
target_link_libraries(nlopt_cxx INTERFACE ${NLOPT_CXX_LIBRARY})
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# The binary lives at build/platoonlab (scripts and benchmarks rely on that path).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_subdirectory(simcore)
add_subdirectory(server)

if(PLATOONLAB_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

enable_testing()
add_subdirectory(tests)
