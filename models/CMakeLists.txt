add_library(uavsim_models airframe.cpp demand.cpp kinematics.cpp model.cpp pointmass.cpp primitives.cpp)
target_include_directories(uavsim_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uavsim_models PUBLIC Eigen3::Eigen)
