/* The C side of the ABI layout test. */
#ifndef AURA_TEST_LAYOUT_C99_H
#define AURA_TEST_LAYOUT_C99_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct aura_abi_fact {
  const char *name;
  size_t value;
} aura_abi_fact;

const aura_abi_fact *aura_abi_facts_c(size_t *count);
int aura_abi_has_field_c(uint32_t monitor_struct_size, int which);

#ifdef __cplusplus
}
#endif

#endif
