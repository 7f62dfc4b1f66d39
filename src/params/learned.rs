//! What a knowledge base records of the model its training ran under: [`LearnedModel`].

use super::{ModelParams, WorldParams};

/// The model as a knowledge base records it: without Approach 7's options, which no learned
/// approach uses, and without the world when it is the default one (which is what a reader
/// fills in), so that a knowledge base written today has the bytes of one written before
/// those options existed. Every other field is written as [`ModelParams`] writes it, in its
/// order.
pub struct LearnedModel<'a>(pub &'a ModelParams);

impl LearnedModel<'_> {
    /// Whether the knowledge base leaves out the field `key`.
    fn leaves_out(&self, key: &str) -> bool {
        match key {
            "velocity_obstacle" => true,
            "world" => self.0.world == WorldParams::default(),
            _ => false,
        }
    }

    /// For `#[serde(serialize_with)]` on a knowledge base's model.
    pub fn serialize_model<S: serde::Serializer>(m: &ModelParams, s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&LearnedModel(m), s)
    }
}

impl serde::Serialize for LearnedModel<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(filter::Fields { view: self, out: s })
    }
}

/// The serializer behind [`LearnedModel`]: [`ModelParams`]' derived `Serialize` writes its
/// fields into it, and it passes them on to the real serializer but for those the view
/// leaves out. It takes a struct only (what `ModelParams` is).
mod filter {
    use serde::ser::{Impossible, SerializeStruct, Serializer};

    use super::LearnedModel;

    pub(super) struct Fields<'v, 'm, S> {
        pub view: &'v LearnedModel<'m>,
        pub out: S,
    }

    pub(super) struct Struct<'v, 'm, T> {
        view: &'v LearnedModel<'m>,
        out: T,
    }

    /// What every method but `serialize_struct` answers.
    fn not_a_struct<T, E: serde::ser::Error>() -> Result<T, E> {
        Err(E::custom("a learned model is a struct"))
    }

    macro_rules! only_a_struct {
        ($($name:ident($($arg:ty),*);)*) => {$(
            fn $name(self, $(_: $arg),*) -> Result<S::Ok, S::Error> {
                not_a_struct()
            }
        )*};
    }

    impl<'v, 'm, S: Serializer> Serializer for Fields<'v, 'm, S> {
        type Ok = S::Ok;
        type Error = S::Error;
        type SerializeStruct = Struct<'v, 'm, S::SerializeStruct>;
        type SerializeSeq = Impossible<S::Ok, S::Error>;
        type SerializeTuple = Impossible<S::Ok, S::Error>;
        type SerializeTupleStruct = Impossible<S::Ok, S::Error>;
        type SerializeTupleVariant = Impossible<S::Ok, S::Error>;
        type SerializeMap = Impossible<S::Ok, S::Error>;
        type SerializeStructVariant = Impossible<S::Ok, S::Error>;

        fn serialize_struct(
            self,
            name: &'static str,
            len: usize,
        ) -> Result<Self::SerializeStruct, S::Error> {
            Ok(Struct {
                view: self.view,
                out: self.out.serialize_struct(name, len)?,
            })
        }

        only_a_struct! {
            serialize_bool(bool); serialize_i8(i8); serialize_i16(i16); serialize_i32(i32);
            serialize_i64(i64); serialize_u8(u8); serialize_u16(u16); serialize_u32(u32);
            serialize_u64(u64); serialize_f32(f32); serialize_f64(f64); serialize_char(char);
            serialize_str(&str); serialize_bytes(&[u8]); serialize_none(); serialize_unit();
            serialize_unit_struct(&'static str);
            serialize_unit_variant(&'static str, u32, &'static str);
        }

        fn serialize_some<T: ?Sized + serde::Serialize>(self, _: &T) -> Result<S::Ok, S::Error> {
            not_a_struct()
        }
        fn serialize_newtype_struct<T: ?Sized + serde::Serialize>(
            self,
            _: &'static str,
            _: &T,
        ) -> Result<S::Ok, S::Error> {
            not_a_struct()
        }
        fn serialize_newtype_variant<T: ?Sized + serde::Serialize>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<S::Ok, S::Error> {
            not_a_struct()
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, S::Error> {
            not_a_struct()
        }
        fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, S::Error> {
            not_a_struct()
        }
        fn serialize_tuple_struct(
            self,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleStruct, S::Error> {
            not_a_struct()
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant, S::Error> {
            not_a_struct()
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, S::Error> {
            not_a_struct()
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant, S::Error> {
            not_a_struct()
        }
    }

    impl<T: SerializeStruct> SerializeStruct for Struct<'_, '_, T> {
        type Ok = T::Ok;
        type Error = T::Error;

        fn serialize_field<V: ?Sized + serde::Serialize>(
            &mut self,
            key: &'static str,
            value: &V,
        ) -> Result<(), T::Error> {
            if self.view.leaves_out(key) {
                self.out.skip_field(key)
            } else {
                self.out.serialize_field(key, value)
            }
        }

        fn skip_field(&mut self, key: &'static str) -> Result<(), T::Error> {
            self.out.skip_field(key)
        }

        fn end(self) -> Result<T::Ok, T::Error> {
            self.out.end()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::kb::{shipped, KnowledgeBase};

    /// The top-level keys of a pretty-printed JSON object, in their order.
    fn keys(pretty: &str) -> Vec<String> {
        pretty
            .lines()
            .filter_map(|l| l.strip_prefix("  \""))
            .filter_map(|l| l.split_once("\":").map(|(k, _)| k.to_string()))
            .collect()
    }

    #[test]
    fn the_view_is_the_model_without_approach_7_and_a_default_world() {
        let mut m = ModelParams::default();
        let full = serde_json::to_string_pretty(&m).unwrap();
        let view = serde_json::to_string_pretty(&LearnedModel(&m)).unwrap();
        let mut expected = keys(&full);
        expected.retain(|k| k != "velocity_obstacle" && k != "world");
        assert!(expected.len() > 20, "{expected:?}");
        assert_eq!(
            keys(&view),
            expected,
            "the other fields, in the model's order"
        );
        let mut full_value = serde_json::to_value(&m).unwrap();
        let o = full_value.as_object_mut().unwrap();
        o.remove("velocity_obstacle");
        o.remove("world");
        assert_eq!(serde_json::to_value(LearnedModel(&m)).unwrap(), full_value);

        m.world.obstacle_gap_m *= 0.5;
        let view = serde_json::to_value(LearnedModel(&m)).unwrap();
        assert_eq!(
            view["world"],
            serde_json::to_value(m.world).unwrap(),
            "another world is kept"
        );
        assert!(view.get("velocity_obstacle").is_none());
        let back: ModelParams = serde_json::from_value(view).unwrap();
        assert_eq!(back, m, "what a reader fills in is what was left out");
    }

    #[test]
    fn every_shipped_knowledge_base_writes_back_as_it_was_read() {
        for s in shipped::all() {
            let kb: KnowledgeBase = serde_json::from_slice(s.json).unwrap();
            let text = kb.to_json().unwrap();
            let path = s.json_path();
            if shipped::EQ20.iter().any(|e| e.json_path() == path) {
                assert!(
                    text.as_bytes() == s.json,
                    "{} does not write back byte for byte",
                    path.display()
                );
            } else {
                // The travel-time set was written with Approach 7's options in its model:
                // the same knowledge base, without them.
                let mut read: serde_json::Value = serde_json::from_slice(s.json).unwrap();
                read["training"]["model"]
                    .as_object_mut()
                    .unwrap()
                    .remove("velocity_obstacle");
                let written: serde_json::Value = serde_json::from_str(&text).unwrap();
                assert_eq!(written, read, "{}", path.display());
            }
        }
    }
}
