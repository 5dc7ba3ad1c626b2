// Context: instance, debug messenger, device selection, device and queue.
#include "engine/gpu/context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>

namespace rtm::engine {

// ---------------------------------------------------------------- messages

bool DebugMessages::is_failure(const Message& m) {
  // The loader reports through the same messenger (type GENERAL, id "Loader
  // Message"): e.g. that VK_INSTANCE_LAYERS added the validation layer. That
  // is information about the setup, not about the application's use of the API.
  if (m.id_name == "Loader Message") return false;
  if (m.type & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT))
    return true;
  // Other GENERAL messages (layer start-up notices) count only as errors.
  return (m.severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0;
}

void DebugMessages::record(Message m) {
  std::lock_guard lock(mutex_);
  if (!is_failure(m)) {
    notes_.push_back(std::move(m));
    return;
  }
  if (m.severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
    ++errors_;
  else
    ++warnings_;
  messages_.push_back(std::move(m));
}

std::vector<DebugMessages::Message> DebugMessages::notes() const {
  std::lock_guard lock(mutex_);
  return notes_;
}

std::vector<DebugMessages::Message> DebugMessages::snapshot() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

std::string DebugMessages::to_string() const {
  std::ostringstream out;
  for (const auto& m : snapshot()) {
    out << ((m.severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "[error] " : "[warning] ");
    if (!m.id_name.empty()) out << m.id_name << ": ";
    out << m.text << '\n';
  }
  return out.str();
}

void DebugMessages::clear() {
  std::lock_guard lock(mutex_);
  messages_.clear();
  notes_.clear();
  warnings_ = 0;
  errors_ = 0;
}

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT type,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
  auto* messages = static_cast<DebugMessages*>(user);
  DebugMessages::Message m{severity, type, data && data->pMessageIdName ? data->pMessageIdName : "",
                           data && data->pMessage ? data->pMessage : ""};
  messages->record(std::move(m));
  return VK_FALSE;  // never abort the call: the test decides what a message means
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info(DebugMessages* messages) {
  VkDebugUtilsMessengerCreateInfoEXT info{};
  info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  info.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = debug_callback;
  info.pUserData = messages;
  return info;
}

bool env_validation() {
  const char* v = std::getenv("RTMESH_VALIDATION");
  return v && std::strcmp(v, "1") == 0;
}

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool has_instance_extension(const char* name, const char* layer = nullptr) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(layer, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(layer, &n, exts.data());
  return std::any_of(exts.begin(), exts.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

bool has_device_extension(VkPhysicalDevice pd, const char* name) {
  uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
  return std::any_of(exts.begin(), exts.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

// The first family with graphics (and, when `present` is set, presentation).
std::optional<uint32_t> graphics_family(VkPhysicalDevice pd, VkInstance instance = VK_NULL_HANDLE,
                                        const ContextOptions* present = nullptr) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  for (uint32_t i = 0; i < n; ++i)
    if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)  // graphics implies transfer
      if (!present || !present->present_support || present->present_support(instance, pd, i)) return i;
  return std::nullopt;
}

// Higher is better; negative: unusable.
int device_score(VkPhysicalDevice pd, const ContextOptions& o, VkInstance instance) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(pd, &p);
  if (p.apiVersion < VK_API_VERSION_1_1 || !graphics_family(pd, instance, &o)) return -1;
  for (const auto& e : o.device_extensions)
    if (!has_device_extension(pd, e.c_str())) return -1;
  if (o.present_support && !has_device_extension(pd, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) return -1;
  const bool want_cpu = o.headless && o.prefer_cpu_device;
  switch (p.deviceType) {
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return want_cpu ? 100 : 10;
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 50;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 40;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 30;
    default: return 5;
  }
}

}  // namespace

// ---------------------------------------------------------------- context

Context::Context() : messages_(std::make_unique<DebugMessages>()) {}

Context::~Context() {
  if (owns_ && device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (owns_ && instance_) vkDestroyInstance(instance_, nullptr);
}

Status Context::install_messenger() {
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
  if (!create) return make_error("vkCreateDebugUtilsMessengerEXT not found (is VK_EXT_debug_utils enabled?)");
  auto info = messenger_info(messages_.get());
  if (VkResult r = create(instance_, &info, nullptr, &messenger_); r != VK_SUCCESS)
    return vk_error("vkCreateDebugUtilsMessengerEXT", r);
  return {};
}

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& o) {
  std::unique_ptr<Context> ctx(new Context());
  ctx->validation_ = o.validation || env_validation();
  const bool messenger = o.debug_messenger || ctx->validation_;

  // ---- instance
  uint32_t loader_version = VK_API_VERSION_1_0;
  if (auto enumerate = reinterpret_cast<PFN_vkEnumerateInstanceVersion>(
          vkGetInstanceProcAddr(nullptr, "vkEnumerateInstanceVersion")))
    enumerate(&loader_version);
  const uint32_t wanted = std::max<uint32_t>(o.api_version, VK_API_VERSION_1_1);
  if (loader_version < VK_API_VERSION_1_1)
    return make_error("Vulkan loader supports only 1.0; rtmesh needs 1.1 or newer");
  ctx->api_version_ = std::min(wanted, loader_version);

  std::vector<const char*> layers;
  if (ctx->validation_) {
    if (!has_layer("VK_LAYER_KHRONOS_validation"))
      return make_error(
          "validation requested (options or RTMESH_VALIDATION=1) but VK_LAYER_KHRONOS_validation is not "
          "installed (Debian: vulkan-validationlayers; or set VK_LAYER_PATH)");
    layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  std::vector<const char*> extensions;
  for (const auto& e : o.instance_extensions) {
    if (!has_instance_extension(e.c_str())) return make_error("instance extension " + e + " is not available");
    extensions.push_back(e.c_str());
  }
  // VK_KHR_swapchain (enabled on the device for presentation) requires VK_KHR_surface.
  if (o.present_support && std::none_of(extensions.begin(), extensions.end(), [](const char* e) {
        return std::strcmp(e, VK_KHR_SURFACE_EXTENSION_NAME) == 0;
      })) {
    if (!has_instance_extension(VK_KHR_SURFACE_EXTENSION_NAME))
      return make_error("presentation requested but instance extension " VK_KHR_SURFACE_EXTENSION_NAME
                        " is not available");
    extensions.push_back(VK_KHR_SURFACE_EXTENSION_NAME);
  }
  if (messenger) {
    if (!has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME) &&
        !(ctx->validation_ &&
          has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME, "VK_LAYER_KHRONOS_validation")))
      return make_error("VK_EXT_debug_utils is not available for the debug messenger");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  const bool sync_validation = ctx->validation_ && o.synchronization_validation;
  if (sync_validation) {
    if (!has_instance_extension(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME, "VK_LAYER_KHRONOS_validation"))
      return make_error("synchronization validation needs VK_EXT_validation_features from the validation layer");
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = o.application_name.c_str();
  app.pEngineName = "rtmesh";
  app.apiVersion = ctx->api_version_;
  VkInstanceCreateInfo ici{};
  ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  // Chained so that messages from vkCreateInstance/vkDestroyInstance are recorded too.
  auto chained = messenger_info(ctx->messages_.get());
  if (messenger) ici.pNext = &chained;
  const VkValidationFeatureEnableEXT sync_feature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{};
  features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
  if (sync_validation) {
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = &sync_feature;
    features.pNext = ici.pNext;
    ici.pNext = &features;
  }
  if (VkResult r = vkCreateInstance(&ici, nullptr, &ctx->instance_); r != VK_SUCCESS)
    return vk_error("vkCreateInstance", r);
  if (messenger)
    if (Status s = ctx->install_messenger(); !s) return s.error();

  // ---- physical device
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(ctx->instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(ctx->instance_, &n, devices.data());
  int best = -1;
  for (VkPhysicalDevice pd : devices) {
    int s = device_score(pd, o, ctx->instance_);
    if (s > best) {
      best = s;
      ctx->physical_device_ = pd;
    }
  }
  if (best < 0)
    return make_error(n == 0 ? "no Vulkan physical device (is mesa-vulkan-drivers/lavapipe installed?)"
                      : o.present_support
                          ? "no physical device with Vulkan 1.1, a graphics queue that can present, "
                            "VK_KHR_swapchain and the requested extensions"
                          : "no physical device with Vulkan 1.1, a graphics queue and the requested extensions");
  vkGetPhysicalDeviceProperties(ctx->physical_device_, &ctx->properties_);
  vkGetPhysicalDeviceMemoryProperties(ctx->physical_device_, &ctx->memory_properties_);
  ctx->api_version_ = std::min(ctx->api_version_, ctx->properties_.apiVersion);
  ctx->queue_family_ = *graphics_family(ctx->physical_device_, ctx->instance_, &o);

  // ---- device
  VkPhysicalDeviceFeatures supported{};
  vkGetPhysicalDeviceFeatures(ctx->physical_device_, &supported);
  VkPhysicalDeviceFeatures enabled{};
  if (o.want_fill_mode_non_solid && supported.fillModeNonSolid) enabled.fillModeNonSolid = VK_TRUE;
  ctx->fill_mode_non_solid_ = enabled.fillModeNonSolid == VK_TRUE;

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{};
  qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qci.queueFamilyIndex = ctx->queue_family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  std::vector<const char*> dev_exts;
  for (const auto& e : o.device_extensions) dev_exts.push_back(e.c_str());
  if (o.present_support &&
      std::none_of(o.device_extensions.begin(), o.device_extensions.end(),
                   [](const std::string& e) { return e == VK_KHR_SWAPCHAIN_EXTENSION_NAME; }))
    dev_exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  VkDeviceCreateInfo dci{};
  dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(dev_exts.size());
  dci.ppEnabledExtensionNames = dev_exts.data();
  dci.pEnabledFeatures = &enabled;
  if (VkResult r = vkCreateDevice(ctx->physical_device_, &dci, nullptr, &ctx->device_); r != VK_SUCCESS)
    return vk_error("vkCreateDevice", r);
  vkGetDeviceQueue(ctx->device_, ctx->queue_family_, 0, &ctx->queue_);
  ctx->presentation_ = static_cast<bool>(o.present_support);
  return ctx;
}

Result<std::unique_ptr<Context>> Context::adopt(const ExternalHandles& h) {
  if (!h.instance || !h.physical_device || !h.device || !h.queue)
    return make_error("adopt: instance, physical_device, device and queue must all be set");
  if (h.api_version < VK_API_VERSION_1_1) return make_error("adopt: api_version must be 1.1 or newer");
  std::unique_ptr<Context> ctx(new Context());
  ctx->owns_ = false;
  ctx->instance_ = h.instance;
  ctx->physical_device_ = h.physical_device;
  ctx->device_ = h.device;
  ctx->queue_ = h.queue;
  ctx->queue_family_ = h.queue_family;
  vkGetPhysicalDeviceProperties(h.physical_device, &ctx->properties_);
  vkGetPhysicalDeviceMemoryProperties(h.physical_device, &ctx->memory_properties_);
  ctx->api_version_ = std::min(h.api_version, ctx->properties_.apiVersion);
  if (ctx->properties_.apiVersion < VK_API_VERSION_1_1) return make_error("adopt: physical device is below Vulkan 1.1");

  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(h.physical_device, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(h.physical_device, &n, families.data());
  if (h.queue_family >= n || !(families[h.queue_family].queueFlags & VK_QUEUE_GRAPHICS_BIT))
    return make_error("adopt: queue_family " + std::to_string(h.queue_family) + " has no graphics support");
  ctx->fill_mode_non_solid_ = h.fill_mode_non_solid_enabled;
  if (h.install_debug_messenger)
    if (Status s = ctx->install_messenger(); !s) return s.error();
  return ctx;
}

// ---------------------------------------------------------------- errors

const char* vk_result_name(VkResult r) {
  switch (r) {
#define RTM_CASE(x) \
  case x: return #x;
    RTM_CASE(VK_SUCCESS)
    RTM_CASE(VK_NOT_READY)
    RTM_CASE(VK_TIMEOUT)
    RTM_CASE(VK_EVENT_SET)
    RTM_CASE(VK_EVENT_RESET)
    RTM_CASE(VK_INCOMPLETE)
    RTM_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    RTM_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    RTM_CASE(VK_ERROR_INITIALIZATION_FAILED)
    RTM_CASE(VK_ERROR_DEVICE_LOST)
    RTM_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    RTM_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    RTM_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    RTM_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    RTM_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    RTM_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    RTM_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    RTM_CASE(VK_ERROR_FRAGMENTED_POOL)
    RTM_CASE(VK_ERROR_UNKNOWN)
    RTM_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    RTM_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    RTM_CASE(VK_SUBOPTIMAL_KHR)
    RTM_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    RTM_CASE(VK_ERROR_SURFACE_LOST_KHR)
    RTM_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
#undef RTM_CASE
    default: return "VkResult(unknown)";
  }
}

Error vk_error(const std::string& what, VkResult r) {
  return make_error(what + ": " + vk_result_name(r) + " (" + std::to_string(static_cast<int>(r)) + ")");
}

}  // namespace rtm::engine
