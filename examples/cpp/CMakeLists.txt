# A C++ program that uses clamp's factors through the installed CMake package, with no Rust:
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH=<clamp_factors install prefix>
cmake_minimum_required(VERSION 3.16)
project(clamp_factors_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(clamp_factors 0.1 REQUIRED)

add_executable(gp_prior_chain gp_prior_chain.cpp)
target_link_libraries(gp_prior_chain PRIVATE clamp::factors)

add_executable(reproduce_skill reproduce_skill.cpp)
target_link_libraries(reproduce_skill PRIVATE clamp::factors)

add_executable(check_clearance check_clearance.cpp)
target_link_libraries(check_clearance PRIVATE clamp::factors)

# GPMP2's WAM example written against GPMP2's names (clamp's compatibility layer).
add_executable(wam_planner wam_planner.cpp)
target_link_libraries(wam_planner PRIVATE clamp::factors)

add_executable(replan_moving_obstacle replan_moving_obstacle.cpp)
target_link_libraries(replan_moving_obstacle PRIVATE clamp::factors)
