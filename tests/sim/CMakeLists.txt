breaksim_test(test_sim TIMEOUT 30 test_convex_hull.cpp test_closed_forms.cpp test_hard_cases.cpp test_followup.cpp test_settings.cpp
  test_contact_event.cpp)
target_link_libraries(test_sim PRIVATE breaksim_sim breaksim_scene)
