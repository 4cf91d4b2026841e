# Charts as PNG files (owns PLplot; needs the "pngcairo" driver, Debian plplot-driver-cairo).
add_library(breaksim_report STATIC plot.cpp)
target_link_libraries(breaksim_report PUBLIC breaksim_core PRIVATE PkgConfig::PLPLOT)
