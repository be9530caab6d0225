# SPDX-License-Identifier: BSD-3-Clause
# A user project: proves find_package(roomscan) works from an install prefix (mapping too: its Ceres comes along).
cmake_minimum_required(VERSION 3.16)
project(roomscan_consumer C CXX)
find_package(roomscan 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE roomscan::core roomscan::sim roomscan::mapping)
