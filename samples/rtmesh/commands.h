#pragma once
#include <string>
#include <vector>

int cmd_regularize(const std::vector<std::string>& args);
int cmd_bake(const std::vector<std::string>& args);
int cmd_verify(const std::vector<std::string>& args);
int cmd_info(const std::vector<std::string>& args);
int cmd_bench(const std::vector<std::string>& args);
