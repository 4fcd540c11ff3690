#include "python/errors.hpp"

#include <exception>
#include <string>

#include "core/errors.hpp"

namespace py = pybind11;

namespace hcsl::python {

namespace {

// The classes, created once at import (module state lives as long as the interpreter).
struct ErrorClasses {
  py::object error, config_error, io_error, value_error;
};

ErrorClasses& classes() {
  static ErrorClasses* c = new ErrorClasses();  // never destroyed: outlives the interpreter
  return *c;
}

py::object make_class(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  py::dict namespace_dict;
  namespace_dict["__module__"] = m.attr("__name__");
  namespace_dict["__doc__"] = doc;
  py::object cls = py::reinterpret_borrow<py::object>(reinterpret_cast<PyObject*>(&PyType_Type))(
      name, bases, namespace_dict);
  m.attr(name) = cls;
  return cls;
}

void raise(const py::object& cls, const std::string& text, const py::dict& attributes) {
  py::object exc = cls(text);
  for (auto item : attributes) py::setattr(exc, item.first, item.second);
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

}  // namespace

void register_errors(py::module_& m) {
  py::module_ builtins = py::module_::import("builtins");
  ErrorClasses& c = classes();
  c.error = make_class(m, "Error", py::make_tuple(builtins.attr("RuntimeError")),
                       "Base of every error hcsl raises on purpose; str() is the message the "
                       "command line prints.");
  c.config_error = make_class(m, "ConfigError", py::make_tuple(c.error),
                              "A configuration (scene, capture.json, ...) is wrong: "
                              "'FILE:LINE: KEY.PATH: MESSAGE'. Attributes file, line, key_path, "
                              "message.");
  c.io_error = make_class(m, "IoError", py::make_tuple(c.error, builtins.attr("OSError")),
                          "Reading or writing a file failed: 'PATH: MESSAGE'. Attribute path.");
  c.value_error = make_class(m, "ValueError", py::make_tuple(c.error, builtins.attr("ValueError")),
                             "A value is out of its valid range.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      py::dict a;
      a["file"] = e.file();
      a["line"] = e.line();
      a["key_path"] = e.key_path();
      a["message"] = e.message();
      raise(classes().config_error, e.what(), a);
    } catch (const IoError& e) {
      py::dict a;
      a["path"] = e.path();
      raise(classes().io_error, e.what(), a);
    } catch (const ValueError& e) {
      raise(classes().value_error, e.what(), py::dict());
    } catch (const Error& e) {
      raise(classes().error, e.what(), py::dict());
    }
  });
}

}  // namespace hcsl::python
