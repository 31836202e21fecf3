# vinav_slam2d: the 2-D EKF/AFEKF-SLAM models, filter, simulator and Monte-Carlo study (the paper's section 8.2).
vinav_library(vinav_slam2d estimation/slam2d)
target_link_libraries(vinav_slam2d PUBLIC vinav_estimation TBB::tbb)
