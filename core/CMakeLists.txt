# The base: SIMD wrappers, CPU features, checks, plane storage, memory budget.
tessera_layer(core)
target_sources(tessera_core PRIVATE
  cpu_features.cpp
  huge_pages.cpp
  isa.cpp
  memory_budget.cpp
  memory_budget.cpp
  plane.cpp
)
target_link_libraries(tessera_core PUBLIC TBB::tbb Threads::Threads)
# isa.cpp says which kernels the build has: the same condition as the
# kernels' own sources in gbuffer/ and lighting/.
if(TESSERA_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_property(SOURCE isa.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               "TESSERA_HAVE_AVX2=1;TESSERA_HAVE_AVX512=1")
endif()
