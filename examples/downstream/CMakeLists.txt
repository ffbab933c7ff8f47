# A downstream project: what a user of the installed dlm package writes. Configure it with
# CMAKE_PREFIX_PATH set to the prefix dlm was installed into (scripts/check_package.sh does).
cmake_minimum_required(VERSION 3.18)
project(dlm_downstream LANGUAGES CXX)

find_package(dlm REQUIRED)

add_executable(pendulum_downstream main.cc)
target_compile_features(pendulum_downstream PRIVATE cxx_std_17)
target_link_libraries(pendulum_downstream PRIVATE dlm::dlm)
