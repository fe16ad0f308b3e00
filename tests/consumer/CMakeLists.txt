# A program outside omma's build that finds the installed package, loads a
# calibration and triangulates a point with it (tests/install/).
cmake_minimum_required(VERSION 3.16)
project(omma_consumer LANGUAGES CXX)
find_package(omma 0.1 REQUIRED)
add_executable(omma_consumer consumer.cc)
target_compile_features(omma_consumer PRIVATE cxx_std_17)
target_link_libraries(omma_consumer PRIVATE omma::omma_measure)
