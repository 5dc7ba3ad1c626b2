#pragma once
#include <string>
#include <vector>

int cmd_regularize(const std::vector<std::string>& args);
