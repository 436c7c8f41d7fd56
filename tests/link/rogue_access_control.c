/* A DDS Security access control plugin that does not enforce the local participant's own
 * permissions: it wraps the builtin one (Debian's libdds_security_ac.so) and answers "allowed"
 * to creating any topic, writer or reader. What a peer with valid credentials but a modified DDS
 * would run; the security tests use it to show that the cell's own check of the remote writer
 * (the permissions the peer's CA-signed document grants) is what keeps it out. A test tool. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

#include "dds/security/dds_security_api.h"

static void* builtin;
static plugin_finalize builtin_finalize;

static DDS_Security_boolean allow_writer(dds_security_access_control* i, const DDS_Security_PermissionsHandle h,
                                         const DDS_Security_DomainId d, const char* t, const DDS_Security_Qos* q,
                                         const DDS_Security_PartitionQosPolicy* p,
                                         const DDS_Security_DataTags* g, DDS_Security_SecurityException* e) {
  (void)i; (void)h; (void)d; (void)t; (void)q; (void)p; (void)g; (void)e;
  return true;
}

static DDS_Security_boolean allow_topic(dds_security_access_control* i, const DDS_Security_PermissionsHandle h,
                                        const DDS_Security_DomainId d, const char* t, const DDS_Security_Qos* q,
                                        DDS_Security_SecurityException* e) {
  (void)i; (void)h; (void)d; (void)t; (void)q; (void)e;
  return true;
}

int init_rogue_access_control(const char* argument, void** context, struct ddsi_domaingv* gv) {
  /* the builtin plugin's path: the intruder says it (the link's own SecurityProperties) */
  const char* path = getenv("AVT_BUILTIN_ACCESS_CONTROL");
  builtin = dlopen(path ? path : "/usr/lib/x86_64-linux-gnu/libddsc0debian/libdds_security_ac.so", RTLD_NOW | RTLD_LOCAL);
  if (!builtin) {
    fprintf(stderr, "rogue access control: %s\n", dlerror());
    return -1;
  }
  plugin_init init = (plugin_init)dlsym(builtin, "init_access_control");
  builtin_finalize = (plugin_finalize)dlsym(builtin, "finalize_access_control");
  if (!init || !builtin_finalize || init(argument, context, gv) != 0) return -1;
  dds_security_access_control* ac = (dds_security_access_control*)*context;
  ac->check_create_datawriter = allow_writer;
  ac->check_create_topic = allow_topic;
  return 0;
}

int finalize_rogue_access_control(void* context) {
  return builtin_finalize ? builtin_finalize(context) : 0;
}
