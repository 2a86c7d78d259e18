# The frame driver: the Renderer, variants orchestration, budgets, stats.
tessera_layer(render DEPENDS lighting)
target_sources(tessera_render PRIVATE
  frame_budget.cpp
  renderer.cpp
  stats_json.cpp
)
target_link_libraries(tessera_render PRIVATE nlohmann_json::nlohmann_json)
