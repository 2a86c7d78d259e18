# A downstream project: finds the installed tessera package and links it.
cmake_minimum_required(VERSION 3.22)
project(tessera_consumer LANGUAGES CXX)
find_package(tessera CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE tessera::tessera)
