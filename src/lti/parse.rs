//! (in progress)
pub fn parse_plant(_s: &str) -> crate::Result<super::Plant> { Err(crate::Error::Parse { position: 0, message: "parser not yet built".into() }) }
