# An aarsim module written by a third party: its own CMake project, built against an
# installed aarsim (cmake --install BUILD --prefix PREFIX), nothing else.
#
#   cmake -S deploy/examples/uniform_sensor -B /tmp/us -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build /tmp/us
#   /tmp/us/aar-uniform-sensor --scenario S.yaml --name sensor-1 [--run-dir DIR]
cmake_minimum_required(VERSION 3.20)
project(aar_uniform_sensor LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# Same bits on every host (aarsim's determinism rule): no fused multiply-add.
add_compile_options(-ffp-contract=off)

find_package(aarsim 0.1 REQUIRED)

add_executable(aar-uniform-sensor main.cpp uniform_sensor.cpp)
target_link_libraries(aar-uniform-sensor PRIVATE aarsim::sdk)
