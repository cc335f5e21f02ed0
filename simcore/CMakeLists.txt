# simcore: the platoon model. Pure C++ on Eigen and NLopt; no I/O, JSON, SQL or threads.
file(GLOB SIMCORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(simcore STATIC ${SIMCORE_SOURCES})
target_include_directories(simcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(simcore PUBLIC Eigen3::Eigen PRIVATE nlopt_cxx)
# The same bits on every CPU (docs/model.md section 8): no compiler may fuse a
# multiply and an add into an FMA (aarch64 and x86-64-v3 builds would), and the
# deterministic log and pow of det_math.cc rely on it.
target_compile_options(simcore PRIVATE -ffp-contract=off)
# The batched engine's kernels, one file per instruction-set path, chosen at
# run time (simcore/engine.h). The same IEEE operations on each: no FMA
# (-ffp-contract=off above, and no -mfma), no fast-math.
# -fno-math-errno lets a square root vectorize (it changes no value: sqrt is
# correctly rounded either way).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/batch_sse2.cc
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/batch_avx2.cc
  PROPERTIES COMPILE_OPTIONS "-mavx2;-fno-math-errno")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/batch_avx512.cc
  PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mprefer-vector-width=512;-fno-math-errno")
