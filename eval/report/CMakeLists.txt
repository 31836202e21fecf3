# vinav_report: plots, reports and studies built on the runs (filter plot, 2-D SLAM study report, the paper experiment).
vinav_library(vinav_report eval/report)
target_link_libraries(vinav_report PUBLIC vinav_run vinav_slam2d vinav_sim ${OpenCV_LIBS} PRIVATE fmt::fmt)
