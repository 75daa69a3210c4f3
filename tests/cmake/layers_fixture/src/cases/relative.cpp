// A private header reached by ../: the layer check must refuse it.
#include "../search/private.hpp"
