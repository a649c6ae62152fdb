teleop_add_gtest(test_pseudo_inverse SOURCES test_pseudo_inverse.cpp LIBS teleop::model teleop::test_alloc)
