# An outside project that uses an installed rotrax through find_package(rotrax).
cmake_minimum_required(VERSION 3.25)
project(rotrax_consumer LANGUAGES CXX)
find_package(rotrax 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rotrax::core rotrax::can rotrax::modbus)
