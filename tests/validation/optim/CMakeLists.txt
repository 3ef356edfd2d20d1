underride_add_catch_test(NAME validation_optim SOURCES test_thesis_optimum.cpp test_fit.cpp test_model_routing.cpp
  LIBS underride_optim LABELS "validation;backend")
