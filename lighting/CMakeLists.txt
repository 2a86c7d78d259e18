target_sources(tessera PRIVATE
  flat_pass.cpp
  gouraud.cpp
  light_terms.cpp
  lighting_pass.cpp
  shade_point.cpp
  shading_settings.cpp
  toon_outline.cpp
  vectors.cpp
)
