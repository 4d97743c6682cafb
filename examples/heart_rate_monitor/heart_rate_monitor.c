/* heart_rate_monitor -- an AURA monitor written in C99 against aura/plugin.h alone.
 *
 * It replays heart-rate samples from a CSV file ("t_s,bpm" per line, an optional header
 * line, '#' comments) on the host's clock: for each frame it looks up the newest sample
 * at or before the frame's timestamp and, when that sample is new, writes two state
 * variables of the task (state_schema.json must declare both):
 *
 *   {"state": {"operator_heart_rate": <bpm>, "operator_stressed": <bpm >= threshold_bpm>}}
 *
 * so that the task's safety and reactive rules can read them (docs/plugin-guide.md, "From
 * evidence to a decision"). The world model refuses any other top-level key.
 *
 * Config (validated by the host against the schema below):
 *   {"csv": "path/to/samples.csv", "threshold_bpm": 100,
 *    "heart_rate_variable": "operator_heart_rate", "stressed_variable": "operator_stressed"}
 * A relative "csv" path is taken relative to the task directory. The host reads the
 * config for the plugin (aura_host_api.get_string / get_number, ABI 1.4): a member the
 * config leaves out reads as the "default" the schema below states, so the plugin needs
 * no JSON parser and keeps no defaults of its own.
 *
 * Ownership: everything the host passes is borrowed for the call; the plugin copies the
 * config values it keeps. Threading: the host serializes calls into one instance, so the
 * instance needs no locks, and all of the plugin's state is per instance: a failed create
 * reports its reason through create_with_error's callback (ABI 1.4), so the plugin needs
 * no thread-local storage. It requires ABI 1.4 and says so in its descriptor. */
#include <aura/plugin.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HR_VARIABLE_MAX 128
#define HR_ERROR_MAX 512

typedef struct hr_sample {
  double t_s;
  double bpm;
} hr_sample;

struct aura_instance {
  const aura_host_api *host;
  aura_host_context *ctx;
  double threshold_bpm;
  char heart_rate_variable[HR_VARIABLE_MAX];
  char stressed_variable[HR_VARIABLE_MAX];
  hr_sample *samples;
  size_t count;
  size_t next; /* index of the first sample not yet emitted */
  char error[HR_ERROR_MAX];
};

/* ------------------------------------------------------------------ samples --------- */

/* Cuts the line end off `line` and returns it. */
static char *chomp(char *line) {
  line[strcspn(line, "\r\n")] = '\0';
  return line;
}

static int load_samples(aura_instance *self, const char *path, char why[HR_ERROR_MAX]) {
  FILE *file = fopen(path, "r");
  char line[256];
  size_t cap = 0;
  unsigned line_no = 0;
  if (file == NULL) {
    snprintf(why, HR_ERROR_MAX, "cannot open heart-rate CSV %.400s: %.60s", path, strerror(errno));
    return 0;
  }
  while (fgets(line, sizeof line, file) != NULL) {
    char *rest;
    double t_s, bpm;
    ++line_no;
    if (line[0] == '#' || line[0] == '\n' || line[0] == '\r' || line[0] == '\0') continue;
    if (line_no == 1 && (line[0] < '0' || line[0] > '9') && line[0] != '-' && line[0] != '.') continue; /* header */
    t_s = strtod(line, &rest);
    if (rest == line || *rest != ',') {
      snprintf(why, HR_ERROR_MAX, "%.400s:%u: found \"%.40s\", expected \"t_s,bpm\"", path, line_no,
               chomp(line));
      fclose(file);
      return 0;
    }
    bpm = strtod(rest + 1, &rest);
    while (*rest == ' ' || *rest == '\r' || *rest == '\n') ++rest;
    if (*rest != '\0' || bpm <= 0.0) {
      snprintf(why, HR_ERROR_MAX, "%.400s:%u: found \"%.40s\", expected a positive bpm after the comma",
               path, line_no, chomp(line));
      fclose(file);
      return 0;
    }
    if (self->count > 0 && t_s < self->samples[self->count - 1].t_s) {
      snprintf(why, HR_ERROR_MAX, "%.400s:%u: time %g is before the previous sample's; expected "
               "samples in time order", path, line_no, t_s);
      fclose(file);
      return 0;
    }
    if (self->count == cap) {
      hr_sample *grown;
      cap = cap ? 2 * cap : 64;
      grown = (hr_sample *)realloc(self->samples, cap * sizeof *grown);
      if (grown == NULL) {
        snprintf(why, HR_ERROR_MAX, "out of memory reading %.400s", path);
        fclose(file);
        return 0;
      }
      self->samples = grown;
    }
    self->samples[self->count].t_s = t_s;
    self->samples[self->count].bpm = bpm;
    ++self->count;
  }
  fclose(file);
  if (self->count == 0) {
    snprintf(why, HR_ERROR_MAX, "%.400s holds no samples; expected \"t_s,bpm\" lines", path);
    return 0;
  }
  return 1;
}

/* ------------------------------------------------------------------ the plugin ------ */

static void destroy(aura_instance *self) {
  if (self == NULL) return;
  free(self->samples);
  free(self);
}

/* Reads the config string at `pointer` into out (`capacity` bytes). */
static int config_string(const aura_host_api *host, aura_host_context *ctx, const char *pointer, char *out,
                         size_t capacity, char why[HR_ERROR_MAX]) {
  const aura_status status = host->get_string(ctx, AURA_DOCUMENT_CONFIG, pointer, out, capacity, NULL);
  if (status != AURA_OK) {
    snprintf(why, HR_ERROR_MAX, "config \"%s\": expected a string of at most %lu bytes (status %d)", pointer + 1,
             (unsigned long)(capacity - 1), (int)status);
    return 0;
  }
  return 1;
}

/* Reads the config into `self` and loads the samples; on failure the reason is in `why`. */
static aura_status configure(aura_instance *self, char why[HR_ERROR_MAX]) {
  const aura_host_api *host = self->host;
  char csv[4096];
  char task_dir[4096];
  char path[8192];
  if (!config_string(host, self->ctx, "/csv", csv, sizeof csv, why) ||
      !config_string(host, self->ctx, "/heart_rate_variable", self->heart_rate_variable, HR_VARIABLE_MAX, why) ||
      !config_string(host, self->ctx, "/stressed_variable", self->stressed_variable, HR_VARIABLE_MAX, why)) {
    return AURA_INVALID_ARGUMENT;
  }
  if (host->get_number(self->ctx, AURA_DOCUMENT_CONFIG, "/threshold_bpm", &self->threshold_bpm) != AURA_OK) {
    snprintf(why, HR_ERROR_MAX, "config \"threshold_bpm\": expected a number");
    return AURA_INVALID_ARGUMENT;
  }
  if (csv[0] != '/' &&
      host->get_string(self->ctx, AURA_DOCUMENT_TASK, "/task_dir", task_dir, sizeof task_dir, NULL) == AURA_OK) {
    snprintf(path, sizeof path, "%s/%s", task_dir, csv);
  } else {
    snprintf(path, sizeof path, "%s", csv);
  }
  return load_samples(self, path, why) ? AURA_OK : AURA_INVALID_ARGUMENT;
}

static aura_status create(const aura_host_api *host, aura_host_context *ctx, aura_string_view config,
                          aura_instance **out, aura_string_callback on_error, void *error_user) {
  char why[HR_ERROR_MAX] = "out of memory";
  aura_status status = AURA_ERROR;
  aura_instance *self = (aura_instance *)calloc(1, sizeof *self);
  (void)config; /* read through host->get_* instead */
  *out = NULL;
  if (self != NULL) {
    self->host = host;
    self->ctx = ctx;
    status = configure(self, why);
  }
  if (status != AURA_OK) {
    aura_string_view v;
    v.data = why;
    v.size = strlen(why);
    on_error(error_user, v);
    destroy(self);
    return status;
  }
  {
    char message[256];
    aura_string_view v;
    snprintf(message, sizeof message, "%lu heart-rate samples, stress threshold %g bpm", (unsigned long)self->count,
             self->threshold_bpm);
    v.data = message;
    v.size = strlen(message);
    host->log(ctx, AURA_LOG_INFO, v);
  }
  *out = self;
  return AURA_OK;
}

/* The reason of the instance's last failed call (a host of ABI 1.4 never passes NULL: a
 * failed create reports through its callback). */
static aura_string_view last_error(aura_instance *self) {
  aura_string_view v;
  v.data = self != NULL ? self->error : "";
  v.size = strlen(v.data);
  return v;
}

static aura_status start(aura_instance *self) {
  self->next = 0;
  return AURA_OK;
}

static aura_status stop(aura_instance *self) {
  (void)self;
  return AURA_OK;
}

static aura_status on_frame(aura_instance *self, const aura_frame *frame) {
  const double t_s = (double)frame->timestamp_ns / 1e9;
  size_t newest = self->next;
  char patch[2 * HR_VARIABLE_MAX + 96];
  aura_string_view v;
  aura_status status;
  double bpm;

  /* The newest sample at or before the frame that has not been emitted yet. */
  while (newest < self->count && self->samples[newest].t_s <= t_s) ++newest;
  if (newest == self->next) return AURA_OK; /* nothing new at this time */
  self->next = newest;
  bpm = self->samples[newest - 1].bpm;
  snprintf(patch, sizeof patch, "{\"state\": {\"%s\": %.10g, \"%s\": %s}}", self->heart_rate_variable, bpm,
           self->stressed_variable, bpm >= self->threshold_bpm ? "true" : "false");
  v.data = patch;
  v.size = strlen(patch);
  status = self->host->emit_evidence(self->ctx, v);
  if (status != AURA_OK) {
    snprintf(self->error, sizeof self->error, "the host refused the heart-rate evidence (status %d)", (int)status);
  }
  return status;
}

static aura_string_view capabilities(aura_instance *self) {
  static const char text[] = "{\"every_n_frames\": 1, \"slow\": false}";
  aura_string_view v;
  (void)self;
  v.data = text;
  v.size = sizeof text - 1;
  return v;
}

static const aura_monitor_api monitor_api = {
    sizeof(aura_monitor_api), start, stop, on_frame, NULL /* on_event: not interested */, capabilities};

static const aura_plugin_descriptor descriptor = {
    sizeof(aura_plugin_descriptor),
    AURA_ABI_VERSION_MAJOR,
    4, /* the minor it requires: get_string / get_number and create_with_error are 1.4's */
    AURA_KIND_MONITOR,
    "heart_rate_monitor",
    "1.0.0",
    "replays heart-rate samples from a CSV into the state variables operator_heart_rate / operator_stressed",
    "{\"type\": \"object\","
    " \"properties\": {"
    "   \"csv\": {\"type\": \"string\", \"minLength\": 1, \"description\": \"t_s,bpm samples\"},"
    "   \"threshold_bpm\": {\"type\": \"number\", \"exclusiveMinimum\": 0, \"default\": 100},"
    "   \"heart_rate_variable\": {\"type\": \"string\", \"pattern\": \"^[A-Za-z_][A-Za-z0-9_]*$\","
    "                           \"maxLength\": 127, \"default\": \"operator_heart_rate\"},"
    "   \"stressed_variable\": {\"type\": \"string\", \"pattern\": \"^[A-Za-z_][A-Za-z0-9_]*$\","
    "                         \"maxLength\": 127, \"default\": \"operator_stressed\"}},"
    " \"required\": [\"csv\"], \"additionalProperties\": false}",
    NULL, /* create: this plugin offers only create_with_error */
    destroy,
    last_error,
    &monitor_api,
    NULL,
    NULL,
    create,
    AURA_ABI_VERSION_MINOR /* the SDK it was built with */};

AURA_PLUGIN_EXPORT const aura_plugin_descriptor *aura_plugin_entry(uint32_t host_major, uint32_t host_minor) {
  (void)host_minor; /* the host refuses the plugin itself when its minor is below 4 */
  return host_major == AURA_ABI_VERSION_MAJOR ? &descriptor : NULL;
}
