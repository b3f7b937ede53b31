//! An exact text encoding of script values, for task results and task identities.
//!
//! Results of a batch task travel from the process that computed them (a Slurm array
//! element) to the driver through a file, and the driver's outputs must be byte-identical to
//! a local run's. So the encoding is lossless: a float is written as its 64 IEEE bits in hex,
//! strings are length-prefixed, maps keep Rhai's (sorted) key order.
//!
//! Grammar (one value, no whitespace):
//!
//! ```text
//! value  = "u"                       unit
//!        | "t" | "f"                 true, false
//!        | "i" int ";"               64-bit integer, decimal
//!        | "d" hex16                 f64 bits, 16 hex digits
//!        | "c" u32 ";"               char (code point)
//!        | "s" len ":" bytes         UTF-8 string, len in bytes
//!        | "a" n "[" value* "]"      array of n values
//!        | "m" n "{" (key value)* "}" map of n entries, key = "s" string
//! ```
//!
//! [`identity`] extends it, for hashing only, to the custom values a task's inputs may hold
//! (an FMU is identified by its file; its binary is checked through the result's FMU hashes).

use rhai::{Array, Dynamic, Map};

use crate::script::FmuRef;

/// Encode `v` exactly; `Err` names the first value that has no encoding (a custom type).
pub fn encode(v: &Dynamic) -> Result<String, String> {
    let mut out = String::new();
    write(&mut out, v, false)?;
    Ok(out)
}

/// The identity text of a task input: like [`encode`], and custom values the scenario API
/// defines (an FMU, a system, a table) by a description that does not depend on the process.
pub fn identity(v: &Dynamic) -> Result<String, String> {
    let mut out = String::new();
    write(&mut out, v, true)?;
    Ok(out)
}

fn write(out: &mut String, v: &Dynamic, identity: bool) -> Result<(), String> {
    if v.is_unit() {
        out.push('u');
    } else if let Ok(b) = v.as_bool() {
        out.push(if b { 't' } else { 'f' });
    } else if let Ok(i) = v.as_int() {
        out.push_str(&format!("i{i};"));
    } else if let Ok(x) = v.as_float() {
        out.push_str(&format!("d{:016x}", x.to_bits()));
    } else if let Ok(c) = v.as_char() {
        out.push_str(&format!("c{};", c as u32));
    } else if v.is_string() {
        let s = v.clone().into_string().unwrap_or_default();
        push_str(out, &s);
    } else if v.is_array() {
        let a = v
            .read_lock::<Array>()
            .ok_or("an array that cannot be read")?;
        out.push_str(&format!("a{}[", a.len()));
        for x in a.iter() {
            write(out, x, identity)?;
        }
        out.push(']');
    } else if v.is_map() {
        let m = v.read_lock::<Map>().ok_or("a map that cannot be read")?;
        out.push_str(&format!("m{}{{", m.len()));
        for (k, x) in m.iter() {
            push_str(out, k);
            write(out, x, identity)?;
        }
        out.push('}');
    } else if identity {
        if let Some(f) = v.read_lock::<FmuRef>() {
            out.push('F');
            push_str(out, &f.0.path.to_string_lossy());
        } else if let Some(s) = v.read_lock::<crate::system::SystemSpec>() {
            out.push('S');
            push_str(out, &format!("{:?}", &*s));
        } else if let Some(t) = v.read_lock::<crate::script::Table>() {
            out.push('T');
            push_str(out, &format!("{:?}", &*t));
        } else {
            return Err(format!(
                "a value of type {} (tasks may take numbers, strings, bools, arrays, maps, FMUs, systems and tables)",
                v.type_name()
            ));
        }
    } else {
        return Err(format!(
            "a value of type {} (a task's result must be made of numbers, strings, bools, arrays and maps)",
            v.type_name()
        ));
    }
    Ok(())
}

fn push_str(out: &mut String, s: &str) {
    out.push_str(&format!("s{}:", s.len()));
    out.push_str(s);
}

/// Decode what [`encode`] wrote.
pub fn decode(text: &str) -> Result<Dynamic, String> {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
    };
    let v = p.value()?;
    if p.i != p.s.len() {
        return Err(format!("trailing data at byte {}", p.i));
    }
    Ok(v)
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn next(&mut self) -> Result<u8, String> {
        let c = *self.s.get(self.i).ok_or("unexpected end of data")?;
        self.i += 1;
        Ok(c)
    }

    fn expect(&mut self, c: u8) -> Result<(), String> {
        let got = self.next()?;
        if got == c {
            Ok(())
        } else {
            Err(format!(
                "expected '{}' at byte {}, found '{}'",
                c as char,
                self.i - 1,
                got as char
            ))
        }
    }

    /// Digits (and a leading '-') up to `end`, parsed as `T`.
    fn number<T: std::str::FromStr>(&mut self, end: u8) -> Result<T, String> {
        let start = self.i;
        while self.i < self.s.len() && self.s[self.i] != end {
            self.i += 1;
        }
        let txt = std::str::from_utf8(&self.s[start..self.i]).map_err(|e| e.to_string())?;
        self.expect(end)?;
        txt.parse::<T>()
            .map_err(|_| format!("bad number '{txt}' at byte {start}"))
    }

    fn string(&mut self) -> Result<String, String> {
        self.expect(b's')?;
        let n: usize = self.number(b':')?;
        let end = self.i.checked_add(n).filter(|&e| e <= self.s.len());
        let end = end.ok_or("string runs past the end of data")?;
        let s = std::str::from_utf8(&self.s[self.i..end]).map_err(|e| e.to_string())?;
        self.i = end;
        Ok(s.to_owned())
    }

    fn value(&mut self) -> Result<Dynamic, String> {
        let tag = *self.s.get(self.i).ok_or("unexpected end of data")?;
        if tag == b's' {
            return Ok(Dynamic::from(self.string()?));
        }
        self.i += 1;
        Ok(match tag {
            b'u' => Dynamic::UNIT,
            b't' => Dynamic::TRUE,
            b'f' => Dynamic::FALSE,
            b'i' => Dynamic::from_int(self.number(b';')?),
            b'd' => {
                let end = self.i + 16;
                let hex = self
                    .s
                    .get(self.i..end)
                    .ok_or("a float runs past the end of data")?;
                let hex = std::str::from_utf8(hex).map_err(|e| e.to_string())?;
                let bits = u64::from_str_radix(hex, 16).map_err(|e| e.to_string())?;
                self.i = end;
                Dynamic::from_float(f64::from_bits(bits))
            }
            b'c' => {
                let code: u32 = self.number(b';')?;
                Dynamic::from_char(char::from_u32(code).ok_or("bad char code")?)
            }
            b'a' => {
                let n: usize = self.number(b'[')?;
                let mut a = Array::with_capacity(n.min(1 << 20));
                for _ in 0..n {
                    a.push(self.value()?);
                }
                self.expect(b']')?;
                Dynamic::from_array(a)
            }
            b'm' => {
                let n: usize = self.number(b'{')?;
                let mut m = Map::new();
                for _ in 0..n {
                    let k = self.string()?;
                    let v = self.value()?;
                    m.insert(k.into(), v);
                }
                self.expect(b'}')?;
                Dynamic::from_map(m)
            }
            other => {
                return Err(format!(
                    "unknown tag '{}' at byte {}",
                    other as char,
                    self.i - 1
                ))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let mut m = Map::new();
        m.insert("b".into(), Dynamic::from_float(0.1 + 0.2));
        m.insert("a".into(), Dynamic::from("x: [y] {z} é".to_owned()));
        m.insert("n".into(), Dynamic::from_float(f64::NAN));
        m.insert("neg".into(), Dynamic::from_float(-0.0));
        m.insert("i".into(), Dynamic::from_int(-42));
        m.insert("c".into(), Dynamic::from_char('λ'));
        let arr: Array = vec![
            Dynamic::UNIT,
            Dynamic::TRUE,
            Dynamic::FALSE,
            Dynamic::from_float(f64::INFINITY),
            Dynamic::from_map(m),
            Dynamic::from_array(vec![]),
        ];
        let v = Dynamic::from_array(arr);
        let text = encode(&v).unwrap();
        let back = decode(&text).unwrap();
        assert_eq!(encode(&back).unwrap(), text);
        let a = back.into_array().unwrap();
        let m = a[4].clone().cast::<Map>();
        assert_eq!(
            m["b"].as_float().unwrap().to_bits(),
            (0.1f64 + 0.2).to_bits()
        );
        assert_eq!(m["neg"].as_float().unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(m["n"].as_float().unwrap().is_nan());
        assert_eq!(m["a"].clone().into_string().unwrap(), "x: [y] {z} é");
        assert_eq!(m["c"].as_char().unwrap(), 'λ');
        assert_eq!(a[3].as_float().unwrap(), f64::INFINITY);
    }

    #[test]
    fn corrupt_data_is_an_error_not_a_value() {
        for bad in ["", "a2[u]", "s9:abc", "d12", "m1{s1:a}", "ux", "q"] {
            assert!(decode(bad).is_err(), "{bad} decoded");
        }
    }

    #[test]
    fn custom_results_are_refused_with_the_type() {
        let v = Dynamic::from(std::time::Duration::from_secs(1));
        let e = encode(&v).unwrap_err();
        assert!(e.contains("Duration"), "{e}");
    }
}
