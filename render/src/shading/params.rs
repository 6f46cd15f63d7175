//! NSI attribute values as OSL parameter values: the master's declared type decides the
//! conversion, so a `double` or `int` attribute can set a float parameter.

use nodal_engine::attributes::Attr;
use nodal_nsi::Values;
use nodal_shadevm::oso::{BaseType, Symbol};
use nodal_shadevm::vm::ParamValue;

/// The instance value `attr` gives parameter `param`, or why it cannot.
pub fn param_value(attr: &Attr, param: &Symbol) -> Result<ParamValue, String> {
    let arg = attr.first();
    let values = arg.values();
    let floats = || -> Option<Vec<f32>> {
        Some(match values {
            Values::F32(v) => v.to_vec(),
            Values::F64(v) => v.iter().map(|&x| x as f32).collect(),
            Values::I32(v) => v.iter().map(|&x| x as f32).collect(),
            Values::I64(v) => v.iter().map(|&x| x as f32).collect(),
            _ => return None,
        })
    };
    let ints = || -> Option<Vec<i32>> {
        Some(match values {
            Values::I32(v) => v.to_vec(),
            Values::I64(v) => v
                .iter()
                .map(|&x| x.clamp(i32::MIN as i64, i32::MAX as i64) as i32)
                .collect(),
            // A float for an int parameter: OSL's own conversion truncates.
            Values::F32(v) => v.iter().map(|&x| x as i32).collect(),
            Values::F64(v) => v.iter().map(|&x| x as i32).collect(),
            _ => return None,
        })
    };
    let value = match param.ty.base {
        _ if param.ty.closure => None,
        BaseType::Int => ints().map(ParamValue::Int),
        BaseType::String => match values {
            Values::String(v) => Some(ParamValue::Str(v.iter().map(|s| s.to_string()).collect())),
            _ => None,
        },
        BaseType::Struct => None,
        _ => floats().map(ParamValue::Float),
    };
    value.ok_or_else(|| {
        format!(
            "attribute \"{}\" ({:?}) cannot set parameter \"{}\" ({})",
            arg.name(),
            arg.ty(),
            param.name,
            param.ty
        )
    })
}
