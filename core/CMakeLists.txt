# The base: SIMD wrappers, CPU features, checks, plane storage, memory budget.
tessera_layer(core)
target_sources(tessera_core PRIVATE
  cpu_features.cpp
  memory_budget.cpp
  memory_budget.cpp
  plane.cpp
)
target_link_libraries(tessera_core PUBLIC TBB::tbb Threads::Threads)
