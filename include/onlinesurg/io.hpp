#pragma once
/// Facade of the io component: files, CSV, JSON, YAML, images, PFM, colour maps.
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/yaml.hpp"
