// CheckedPubSubType<Base>: a fastddsgen PubSubType whose deserialize never
// throws. The generated deserialize catches only Fast CDR's
// NotEnoughMemoryException; a payload with a bad encapsulation header (a
// non-zero first octet, an unknown representation kind) makes
// Cdr::read_encapsulation throw BadParamException, which Fast DDS does not
// catch either (ReadTakeCommand::deserialize_sample): it would leave
// DataReader::take_next_sample and end the taking process (std::terminate). Here every Fast CDR exception means
// "not a valid sample" (false), which Fast DDS drops like a short payload.
//
// Same type name and wire format as Base, so it interoperates with plain
// Base endpoints. Every TypedWriter / TypedReader (endpoints.h) registers
// its type through this wrapper; the fuzz targets decode through it too.
#ifndef DTD3_COMMON_DDS_CHECKED_TYPE_H_
#define DTD3_COMMON_DDS_CHECKED_TYPE_H_

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace dtd3::dds {

template <typename Base>
class CheckedPubSubType : public Base {
 public:
  // False for any payload that is not a whole, well-formed Base sample;
  // `data` may then hold a partly decoded sample (the caller discards it).
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Base::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_CHECKED_TYPE_H_
