# The CLI on top of the public API: it includes only <tessera/...> and its
# own app/ headers (an include root of its own, as the layers have).
set(app_root "${PROJECT_BINARY_DIR}/layers/app")
file(MAKE_DIRECTORY "${app_root}")
if(NOT EXISTS "${app_root}/app")
  file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}" "${app_root}/app" SYMBOLIC)
endif()

add_library(tessera_cli_options STATIC cli_options.cpp progress.cpp frames.cpp signals.cpp
            json_line.cpp assemble.cpp)
target_include_directories(tessera_cli_options PUBLIC "${app_root}")
target_link_libraries(tessera_cli_options PUBLIC tessera::tessera PRIVATE tessera_warnings)

add_executable(tessera_cli main.cpp)
set_target_properties(tessera_cli PROPERTIES OUTPUT_NAME tessera)
target_link_libraries(tessera_cli PRIVATE tessera_cli_options tessera_warnings)
if(TESSERA_INSTALL)
  install(TARGETS tessera_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The README's library example: public headers only.
add_executable(tessera_example example.cpp)
target_link_libraries(tessera_example PRIVATE tessera::tessera tessera_warnings)
