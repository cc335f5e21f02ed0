cmake_minimum_required(VERSION 3.25)
project(PlatoonLab LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

option(PLATOONLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(PLATOONLAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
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

enable_testing()
add_subdirectory(tests)
