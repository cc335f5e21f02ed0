# simcore: the platoon model. Pure C++ on Eigen and NLopt; no I/O, JSON, SQL or threads.
file(GLOB SIMCORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(simcore STATIC ${SIMCORE_SOURCES})
target_include_directories(simcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(simcore PUBLIC Eigen3::Eigen PRIVATE nlopt_cxx)
