# examples/ros2_control_shape.cpp against the C library the Python package installs:
#
#     cmake -S examples -B build -Dmotionforce_DIR="$(python -m motionforce.c --cmake-dir)"
#     cmake --build build
#     ./build/ros2_control_shape python/motionforce/scenarios/paper-holonomic.toml
#
# The target motionforce::motionforce carries the header's folder, the library and an
# rpath to its folder: nothing else to set.
cmake_minimum_required(VERSION 3.16)
project(motionforce_examples LANGUAGES CXX)

find_package(motionforce 0.1 CONFIG REQUIRED)

add_executable(ros2_control_shape ros2_control_shape.cpp)
target_compile_features(ros2_control_shape PRIVATE cxx_std_17)
target_link_libraries(ros2_control_shape PRIVATE motionforce::motionforce)
