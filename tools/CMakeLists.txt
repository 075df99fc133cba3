add_library(uavsim_cli STATIC cli_common.cpp cmd_run.cpp)
target_link_libraries(uavsim_cli PUBLIC uavsim_sim CLI11::CLI11)
add_executable(uavsim uavsim.cpp)
target_link_libraries(uavsim PRIVATE uavsim_cli)
