add_library(tessera_cli_options STATIC cli_options.cpp)
target_link_libraries(tessera_cli_options PUBLIC tessera::tessera PRIVATE tessera_warnings)

add_executable(tessera_cli main.cpp)
set_target_properties(tessera_cli PROPERTIES OUTPUT_NAME tessera)
target_link_libraries(tessera_cli PRIVATE tessera_cli_options OpenEXR::OpenEXR tessera_warnings)
if(TESSERA_INSTALL)
  install(TARGETS tessera_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The README's library example.
add_executable(tessera_example example.cpp)
target_link_libraries(tessera_example PRIVATE tessera::tessera tessera_warnings)
